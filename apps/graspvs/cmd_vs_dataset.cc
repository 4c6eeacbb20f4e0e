#include <cstdio>
#include <unistd.h>

#include <iostream>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>

#include "commands.h"
#include "controller.h"
#include "graspvs/data/vs_dataset.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/common/progress.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/sim/onpolicy.h"
#include "graspvs/sim/sim_config.h"
#include "graspvs/train/launch.h"

namespace graspvs::app {

namespace {

// What a dataset on disk holds, per scene and in total (the pair count uses BuildPairs' rule).
nlohmann::json DiskSummary(const VsDataset& ds) {
  nlohmann::json scenes = nlohmann::json::array();
  int64_t pairs = 0;
  for (const VsScene& s : ds.scenes) {
    const int64_t p = PairCount(s.Count(PoseSet::kHigh), s.Count(PoseSet::kMid), s.Count(PoseSet::kLow),
                                s.Count(PoseSet::kAll));
    scenes.push_back({{"name", s.name}, {"views", s.views.size()}, {"high", s.Count(PoseSet::kHigh)},
                      {"mid", s.Count(PoseSet::kMid)}, {"low", s.Count(PoseSet::kLow)},
                      {"unassigned", s.Count(PoseSet::kAll)}, {"manifest", s.has_manifest}, {"pairs", p}});
    pairs += p;
  }
  return {{"root", ds.root}, {"scenes", scenes}, {"views", ds.NumViews()}, {"pairs", pairs}};
}

void PrintTable(const nlohmann::json& j) {
  std::printf("%-36s %6s %6s %6s %9s\n", "scene", "high", "mid", "low", "pairs");
  for (const auto& s : j["scenes"])
    std::printf("%-36s %6d %6d %6d %9lld\n", s.value("name", std::string("")).c_str(), s["high"].get<int>(),
                s["mid"].get<int>(), s["low"].get<int>(), static_cast<long long>(s["pairs"].get<int64_t>()));
  std::printf("total: %zu scenes, %lld pairs\n", j["scenes"].size(), static_cast<long long>(j["pairs"].get<int64_t>()));
}

// The launcher of --nproc: the workers are this command again with --part (each renders its
// RANK of WORLD_SIZE into the begun folder); `finish` assembles the parts, `abandon` removes
// them when any worker fails.
nlohmann::json RunParts(int nproc, const std::function<nlohmann::json()>& finish, const std::function<void()>& abandon) {
  try {
    std::vector<std::string> args = OwnArgsWithout("--nproc");
    args.push_back("--part");
    RunWorkers(nproc, args, 0, "Nothing was written: run the command again.");  // no collective to wait for
    return finish();
  } catch (...) {
    abandon();
    throw;
  }
}

void PrintOnPolicy(const nlohmann::json& s, bool json) {
  if (json) return PrintJson(s);
  std::printf("%d episodes (%d converged, %d lost the target; median final error %.1f mm, %.2f deg): %lld views, "
              "%lld pairs in %.0f s -> %s\n",
              s["episodes"].get<int>(), s["converged"].get<int>(), s["lost"].get<int>(),
              s["median_final_mm"].get<double>(), s["median_final_deg"].get<double>(),
              static_cast<long long>(s["views"].get<int64_t>()), static_cast<long long>(s["pairs"].get<int64_t>()),
              s["seconds"].get<double>(), s["root"].get<std::string>().c_str());
}

}  // namespace

void RegisterVsDataset(CLI::App& root) {
  auto* cmd = root.add_subcommand("vs-dataset", "make, count or summarise a visual-servoing dataset");
  cmd->require_subcommand(1);
  static std::string config, out, dir;
  static std::vector<std::string> sets;
  static bool json = false;

  auto* make = cmd->add_subcommand("make", "render a VS dataset from real photos (scenes.*, poses.*, ...)");
  make->add_option("--config", config, "YAML config (keys not given take the defaults: the paper's 20 scenes)");
  make->add_option("--set", sets, "override a key: --set poses.high=200 (repeatable)");
  make->add_option("--out", out, "output folder (default: the config's data.root)");
  make->add_flag("--json", json, "print one JSON object");
  static int nproc = 1;
  static bool part = false;
  make->add_option("--nproc", nproc, "render in N processes on this machine (--threads each); the same files as one")
      ->check(CLI::PositiveNumber);
  make->add_flag("--part", part, "")->group("");  // a worker of --nproc: its part is RANK of WORLD_SIZE
  make->callback([] {
    const auto t0 = std::chrono::steady_clock::now();
    const Config cfg = Config::Load(config, sets);
    const VsMakeOptions o = ReadVsMakeOptions(cfg);
    const std::string dest = out.empty() ? cfg.Get<std::string>("data.root") : out;
    const WorldEnv world = part ? WorldEnv::FromEnvironment() : WorldEnv{};
    const bool tty = !json && isatty(2) && world.rank == 0;
    const auto show = [tty](int done, int total) {
      if (tty) std::fprintf(stderr, "\r  %d/%d scenes rendered", done, total), std::fflush(stderr);
    };
    if (part) return RenderVsDatasetPart(o, dest, world.rank, world.world_size, show);
    nlohmann::json s;
    if (nproc == 1) {
      s = MakeVsDataset(o, dest, show);
    } else {  // the workers are this command again, each rendering every nproc-th scene
      BeginVsDataset(o, dest);
      s = RunParts(
          nproc,
          [&] { return FinishVsDataset(o, dest, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()); },
          [&] { AbandonVsDataset(dest); });
    }
    if (tty) std::fprintf(stderr, "\n");
    if (json) return PrintJson(s);
    PrintTable(s);
    std::printf("%lld views (%lld poses dropped for not showing the object) in %.0f s -> %s (preview.png)\n",
                static_cast<long long>(s["views"].get<int64_t>()), static_cast<long long>(s["dropped"].get<int64_t>()),
                s["seconds"].get<double>(), dest.c_str());
  });

  auto* pairs = cmd->add_subcommand("pairs", "views and pairs a config would give, computed without rendering");
  pairs->add_option("--config", config, "YAML config");
  pairs->add_option("--set", sets, "override a key (repeatable)");
  pairs->add_flag("--json", json, "print one JSON object");
  pairs->callback([] {
    const VsMakeOptions o = ReadVsMakeOptions(Config::Load(config, sets));
    nlohmann::json scenes = nlohmann::json::array();
    for (int s = 0; s < o.NumScenes(); ++s) {
      const auto c = o.SceneCounts(s);
      const std::string copy = o.vary.copies > 1 ? " #" + std::to_string(s % o.vary.copies) : "";
      scenes.push_back({{"name", o.scenes[s / o.vary.copies].path + copy}, {"high", c[0]}, {"mid", c[1]}, {"low", c[2]},
                        {"pairs", PairCount(c[0], c[1], c[2])}});
    }
    const nlohmann::json j = {{"scenes", scenes}, {"views", o.poses.count[0] + o.poses.count[1] + o.poses.count[2]},
                              {"pairs", o.PlannedPairs()}};
    if (json) return PrintJson(j);
    PrintTable(j);
  });

  static std::string vs_checkpoint, from;
  auto* onpolicy = cmd->add_subcommand(
      "onpolicy", "run a VS controller over a dataset's scenes and write the views it visits, labelled (DAgger)");
  onpolicy->add_option("--config", config, "YAML config: onpolicy.*, servo.*, robot.*, photometric.*");
  onpolicy->add_option("--set", sets, "override a key (repeatable)");
  onpolicy->add_option("--vs-checkpoint", vs_checkpoint, "the VS model that drives (servo.controller cnn)");
  onpolicy->add_option("--from", from, "VS dataset whose scenes the episodes run on (default: data.root)");
  onpolicy->add_option("--out", out, "output folder (a VS dataset of one scene per episode)")->required();
  onpolicy->add_flag("--json", json, "print one JSON object");
  static int onpolicy_nproc = 1;
  static bool onpolicy_part = false;
  onpolicy->add_option("--nproc", onpolicy_nproc, "run the episodes in N processes on this machine (--threads each)")
      ->check(CLI::PositiveNumber);
  onpolicy->add_flag("--part", onpolicy_part, "")->group("");  // a worker of --nproc: RANK of WORLD_SIZE
  onpolicy->callback([] {
    const auto t0 = std::chrono::steady_clock::now();
    const Config cfg = Config::Load(config, sets);
    const OnPolicyOptions o = ReadOnPolicyOptions(cfg);
    const SimConfig sim = ReadSimConfig(cfg);
    const VsDataset base = LoadVsDataset(from.empty() ? cfg.Get<std::string>("data.root") : from);
    const WorldEnv world = onpolicy_part ? WorldEnv::FromEnvironment() : WorldEnv{};
    std::unique_ptr<VsPredictor> holder;  // loaded by the launcher too: a bad checkpoint fails once, here
    const VsController controller = MakeController(sim, vs_checkpoint, &holder);
    if (onpolicy_nproc > 1) {  // the workers are this command again, each running every nproc-th episode
      BeginOnPolicy(base, o, out);
      return PrintOnPolicy(
          RunParts(
              onpolicy_nproc,
              [&] { return FinishOnPolicy(base, o, out, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()); },
              [&] { AbandonOnPolicy(out); }),
          json);
    }
    // Progress on stderr (stdout may hold the JSON): redrawn on a terminal, logged in a pipeline.
    std::optional<Progress> progress;  // one for the world: rank 0's, counting every part's episodes
    if (world.rank == 0) progress.emplace("on-policy episode", o.episodes, !json && isatty(2));
    const auto show = [&](int done, int) {
      if (progress) progress->Update(done);
    };
    if (onpolicy_part) return RunOnPolicyPart(base, o, sim, controller, out, world.rank, world.world_size, show);
    PrintOnPolicy(CollectOnPolicy(base, o, sim, controller, out, show), json);
  });

  auto* summary = cmd->add_subcommand("summary", "scenes, views and pairs of a VS dataset folder");
  summary->add_option("--root", dir, "VS dataset folder")->required();
  summary->add_flag("--json", json, "print one JSON object");
  summary->callback([] {
    const nlohmann::json j = DiskSummary(LoadVsDataset(dir));
    if (json) return PrintJson(j);
    PrintTable(j);
  });
}

}  // namespace graspvs::app
