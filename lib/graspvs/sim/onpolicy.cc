#include "graspvs/sim/onpolicy.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/stats.h"
#include "graspvs/common/files.h"
#include "graspvs/common/partial_folder.h"
#include "graspvs/common/rng.h"
#include "graspvs/config/vs_config.h"

namespace fs = std::filesystem;

namespace graspvs {

std::string OnPolicyOptions::Validate() const {
  if (episodes < 1 || episodes > 1000000) return "onpolicy.episodes must be in [1, 1000000]";
  if (max_iterations < 1 || max_iterations > 100000) return "onpolicy.max_iterations must be in [1, 100000]";
  if (keep_every < 1) return "onpolicy.keep_every must be >= 1";
  if (desired_views < 1 || desired_views > 100) return "onpolicy.desired_views must be in [1, 100]";
  for (double v : desired_sd)
    if (!(v >= 0)) return "onpolicy.desired_sd standard deviations must be >= 0";
  for (double v : start_sd)
    if (!(v >= 0)) return "onpolicy.start_sd standard deviations must be >= 0";
  if (!(min_visible >= 0 && min_visible <= 1)) return "onpolicy.min_visible must be in [0, 1]";
  return "";
}

OnPolicyOptions ReadOnPolicyOptions(const Config& c) {
  OnPolicyOptions o;
  o.episodes = c.Get<int>("onpolicy.episodes");
  o.max_iterations = c.Get<int>("onpolicy.max_iterations");
  o.keep_every = c.Get<int>("onpolicy.keep_every");
  o.desired_views = c.Get<int>("onpolicy.desired_views");
  o.desired_sd = ReadPoseKey(c, "onpolicy.desired_sd");
  o.start_sd = ReadPoseKey(c, "onpolicy.start_sd");
  o.min_visible = c.Get<double>("onpolicy.min_visible");
  c.Check(o.Validate());
  return o;
}

namespace {

void WriteView(const fs::path& dir, int n, const cv::Mat& img) {
  const std::string path = (dir / (std::to_string(n) + ".png")).string();
  if (!cv::imwrite(path, img, {cv::IMWRITE_PNG_COMPRESSION, 1})) throw Error(path + ": cannot write");
}

}  // namespace

namespace {

std::vector<const VsScene*> EpisodeScenes(const VsDataset& base) {
  std::vector<const VsScene*> scenes;
  for (const VsScene& s : base.scenes)
    if (s.has_manifest) scenes.push_back(&s);
  if (scenes.empty()) throw DataError(base.root + ": no scene with a scene.yaml to run episodes on");
  return scenes;
}

// Episode e on its EpisodeScene, from seeds of e alone: its folder in `tmp` and its entry of
// summary.json's per_episode (with "converged", which the summary counts).
nlohmann::json RunEpisode(const VsScene& sc, const OnPolicyOptions& o, const SimConfig& sim,
                          const VsController& controller, int e, const fs::path& tmp, const std::string& prefix) {
  ServoOptions servo = sim.servo;
  servo.max_iterations = o.max_iterations;
  const PhotometricOptions still = sim.photo.WithoutVariation();
  const PlanarScene scene = ManifestScene(sc);
  const CameraIntrinsics& camera = sc.manifest.camera;
  Rng rng(Rng::Derive(sim.seed ^ 0x0DA66E4, e));
  // N(around, sd) per axis, drawn again until the view shows the object.
  auto draw = [&](const Pose6& around, const Pose6& sd, const std::string& what) {
    for (int tries = 0; tries < 1000; ++tries) {
      Pose6 p = around;
      for (int a = 0; a < 6; ++a) p[a] += sd[a] * rng.Normal();
      if (VisibleObjectFraction(scene, camera, p) >= o.min_visible) return p;
    }
    throw OptionError(sc.dir + ": 1000 " + what + " poses in a row miss the object; lower onpolicy." + what + "_sd");
  };
  const Pose6 desired = draw(sc.manifest.reference, o.desired_sd, "desired");
  const Pose6 start = draw(desired, o.start_sd, "start");
  const uint64_t episode_seed = rng.Next();
  const ServoResult r = RunServo(scene, camera, desired, start, controller, sim.robot, servo, sim.photo, episode_seed);

  char name[32];
  std::snprintf(name, sizeof name, "_e%04d", e);
  const fs::path dir = tmp / (prefix + name);
  fs::create_directories(dir);
  fs::copy_file(fs::path(sc.dir) / sc.manifest.texture, dir / "texture.png");
  std::vector<VsView> views;
  for (int k = 0; k < o.desired_views; ++k) {  // the first as the loop sees it, the rest as captures
    VsView v;
    v.n = k;
    v.pose = desired;
    v.set = PoseSet::kLow;
    WriteView(dir, k, k == 0 ? RenderView(scene, camera, desired, still, 0)
                             : RenderView(scene, camera, desired, sim.photo, Rng::Derive(episode_seed, 1000000 + k)));
    views.push_back(v);
  }
  for (size_t i = 0; i < r.steps.size(); i += o.keep_every) {
    const ServoStep& s = r.steps[i];
    if (s.visible < o.min_visible) continue;
    VsView v;
    v.n = static_cast<int>(views.size());
    v.pose = s.pose;
    v.set = PoseSet::kHigh;
    WriteView(dir, v.n, ServoFrame(scene, camera, s.pose, sim.photo, episode_seed, static_cast<int>(i)));  // as the loop saw it
    views.push_back(v);
  }
  VsSceneManifest m = sc.manifest;
  m.texture = "texture.png";
  // m.reference stays the base scene's: it places the photo on the table (PlaceTexture); the
  // episode's desired pose is its Low views' pose in Labels.txt.
  m.seed = sim.seed;
  m.low = {0, o.desired_views - 1};
  m.high = {o.desired_views, static_cast<int>(views.size()) - 1};
  m.mid = {};
  WriteVsLabels((dir / "Labels.txt").string(), views);
  WriteSceneManifest((dir / "scene.yaml").string(), m);
  const int visited = static_cast<int>(views.size()) - o.desired_views;
  return {{"name", prefix + name},        {"scene", sc.name},           {"stop_reason", r.stop_reason},
          {"iterations", r.iterations},   {"final_error", r.final_error}, {"views", views.size()},
          {"pairs", PairCount(visited, 0, o.desired_views)}, {"converged", r.converged}};
}

}  // namespace

size_t EpisodeScene(int e, int episodes, size_t scenes) {
  if (static_cast<size_t>(episodes) >= scenes) return static_cast<size_t>(e) % scenes;
  return static_cast<size_t>(static_cast<uint64_t>(e) * scenes / episodes);
}

std::uintmax_t OnPolicyBytes(const VsDataset& base, const OnPolicyOptions& o) {
  const std::vector<const VsScene*> scenes = EpisodeScenes(base);
  std::uintmax_t view_bytes = 0, views = 0, bytes = 0;
  for (const VsScene* sc : scenes)
    for (size_t v = 0; v < sc->views.size(); ++v, ++views) view_bytes += fs::file_size(sc->ImagePath(v));
  for (int e = 0; e < o.episodes; ++e) {  // each episode copies its scene's texture
    const VsScene& sc = *scenes[EpisodeScene(e, o.episodes, scenes.size())];
    bytes += fs::file_size(fs::path(sc.dir) / sc.manifest.texture);
  }
  const std::uintmax_t views_per_episode = o.desired_views + (o.max_iterations + o.keep_every - 1) / o.keep_every;
  return bytes + (views ? o.episodes * views_per_episode * (view_bytes / views) : 0);
}

void BeginOnPolicy(const VsDataset& base, const OnPolicyOptions& o, const std::string& out_dir) {
  if (const std::string why = o.Validate(); !why.empty()) throw OptionError(why);
  PartialFolder(out_dir).Begin(OnPolicyBytes(base, o), "the on-policy step (" + std::to_string(o.episodes) + " episodes)");
}

void RunOnPolicyPart(const VsDataset& base, const OnPolicyOptions& o, const SimConfig& sim,
                     const VsController& controller, const std::string& out_dir, int part, int parts,
                     const std::function<void(int, int)>& progress) {
  if (parts < 1 || part < 0 || part >= parts)
    throw OptionError("part " + std::to_string(part) + " of " + std::to_string(parts) + " does not exist");
  const std::vector<const VsScene*> scenes = EpisodeScenes(base);
  const PartialFolder folder(out_dir);
  folder.RequireBegun();
  const std::string prefix = fs::path(folder.out()).filename().string();
  for (int e = part; e < o.episodes; e += parts) {
    folder.MarkDone(e, RunEpisode(*scenes[EpisodeScene(e, o.episodes, scenes.size())], o, sim, controller, e, folder.tmp(), prefix));
    if (progress) progress(folder.CountDone(), o.episodes);
  }
}

nlohmann::json FinishOnPolicy(const VsDataset& base, const OnPolicyOptions& o, const std::string& out_dir,
                              double seconds) {
  const PartialFolder folder(out_dir);
  int64_t views_total = 0, pairs_total = 0;
  int converged = 0, lost = 0;
  std::vector<double> final_mm, final_deg;
  nlohmann::json episodes = nlohmann::json::array();
  for (nlohmann::json& ep : folder.Collect(o.episodes, "episode")) {
    const std::array<double, 6> f = ep["final_error"];
    converged += ep["converged"].get<bool>();
    lost += ep["stop_reason"] == "target_lost";
    final_mm.push_back(ErrorMm(f));
    final_deg.push_back(ErrorDeg(f));
    views_total += ep["views"].get<int64_t>();
    pairs_total += ep["pairs"].get<int64_t>();
    ep.erase("converged");
    episodes.push_back(std::move(ep));
  }
  nlohmann::json summary = {
      {"root", folder.out()},         {"from", base.root},
      {"episodes", o.episodes},       {"views", views_total},
      {"pairs", pairs_total},         {"converged", converged},
      {"lost", lost},                 {"median_final_mm", Median(final_mm)},
      {"median_final_deg", Median(final_deg)},
      {"seconds", seconds},
      {"per_episode", episodes}};
  WriteJsonFile((fs::path(folder.tmp()) / "summary.json").string(), summary);
  folder.Commit();
  summary.erase("per_episode");
  return summary;
}

void AbandonOnPolicy(const std::string& out_dir) { PartialFolder(out_dir).Abandon(); }

nlohmann::json CollectOnPolicy(const VsDataset& base, const OnPolicyOptions& o, const SimConfig& sim,
                               const VsController& controller, const std::string& out_dir,
                               const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  BeginOnPolicy(base, o, out_dir);
  try {
    RunOnPolicyPart(base, o, sim, controller, out_dir, 0, 1, progress);
    return FinishOnPolicy(base, o, out_dir,
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (...) {
    AbandonOnPolicy(out_dir);
    throw;
  }
}

}  // namespace graspvs
