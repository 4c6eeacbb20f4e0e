#include <iostream>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/train/grasp_train.h"
#include "graspvs/train/launch.h"
#include "graspvs/train/val_score.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/train/vs_train.h"

namespace graspvs::app {

void RegisterTrain(CLI::App& root) {
  auto* cmd = root.add_subcommand("train", "train a network from a YAML config into a run folder");
  static std::string config, out, resume;
  static std::vector<std::string> sets;
  static bool json = false;
  static int nproc = 1;
  cmd->add_option("--config", config, "YAML config (keys not given take the defaults)");
  cmd->add_option("--set", sets, "override a key: --set train.epochs=2 (repeatable)");
  cmd->add_option("--out", out, "run folder (default: runs/<config name>)");
  cmd->add_option("--resume", resume, "continue the run in this folder from checkpoints/last.pt");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->add_option("--nproc", nproc,
                  "data-parallel: N processes on this machine (--threads each), one global batch; "
                  "several hosts: the torchrun variables instead (docs/training.md)")
      ->check(CLI::PositiveNumber);
  cmd->callback([] {
    if (nproc > 1) {  // the launcher: the workers are this command again, as ranks of one world
      RunWorkers(nproc, OwnArgsWithout("--nproc"));
      return;
    }
    const bool printer = WorldEnv::FromEnvironment().rank == 0;  // one answer for the world
    nlohmann::json result;
    if (!resume.empty()) {
      if (!config.empty()) throw OptionError("--resume uses the run's own config.yaml: drop --config");
      // The run's own config says which network it trains.
      const bool vs = IsVsConfig(Config::Load(resume + "/config.yaml"));
      result = vs ? ResumeVs(resume, sets) : ResumeGrasp(resume, sets);
    } else {
      if (config.empty() && out.empty()) throw OptionError("give --config FILE (or --out RUN to train on defaults)");
      const Config cfg = Config::Load(config, sets);
      std::string run = out;
      if (run.empty()) {
        std::string stem = config.substr(config.find_last_of('/') + 1);
        stem = stem.substr(0, stem.find_last_of('.'));
        run = "runs/" + stem;
      }
      result = IsVsConfig(cfg) ? TrainVs(cfg, run) : TrainGrasp(cfg, run);
    }
    if (!printer) return;
    if (json)
      PrintJson(result);
    else
      std::cout << "run " << result["run"].get<std::string>() << ": " << result["steps"]
                << " steps in " << static_cast<int>(result["seconds"].get<double>())
                << " s; validation "
                << (HasValidationScore(result["val"]) ? result["val"].dump() : std::string("none"))
                << "\n";
  });
}

}  // namespace graspvs::app
