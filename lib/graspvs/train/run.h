// Internal: what every training run shares, whatever the network (grasp_train.cc, vs_train.cc):
// the run folder's guard, the log file, the optimiser, and the trainer with its standard hooks.
#pragma once

#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/train/trainer.h"

namespace graspvs {

// Copies the log to `path` while it lives (a cv run trains several folds in one process: each
// fold's train.log gets its own lines only).
class LogFile {
 public:
  explicit LogFile(const std::string& path);
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

 private:
  std::shared_ptr<void> sink_;
};

std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(const OptimOptions& o, torch::nn::Module& m);

// Runs `body` on a new run folder: refuses a folder that already holds a run, and removes the
// folder again when `body` fails before its first checkpoint (nothing half-written).
nlohmann::json NewRun(const std::string& run_dir, const std::function<nlohmann::json()>& body);

// The config of a run folder that can be resumed (config.yaml and checkpoints/last.pt exist),
// with `overrides` applied.
Config ResumableConfig(const std::string& run_dir, const std::vector<std::string>& overrides);

// The trainer with the metrics, checkpoint, plot and progress hooks; on resume it first loads
// checkpoints/last.pt (model, optimiser, counters, RNG). Returns the final state.
TrainState RunTrainer(TrainTask& task, torch::optim::Optimizer& optimizer, const OptimOptions& o,
                      const TrainOptions& t, const Config& cfg, const std::string& run_dir, bool resume);

}  // namespace graspvs
