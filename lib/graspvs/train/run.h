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
#include "graspvs/train/data_parallel.h"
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

// train.device as a LibTorch device. Refused (Invalid, naming the key) where this build or this
// run cannot use it: cuda without a CUDA device (Debian's LibTorch is built for the CPU only),
// or cuda with data-parallel ranks (their collectives are Gloo's on the CPU; no NCCL here).
torch::Device TrainingDevice(const Config& cfg, const TrainOptions& t, bool distributed);

std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(const OptimOptions& o, torch::nn::Module& m);

// Runs `body` on a new run folder, holding its lock: refuses a folder that already holds a run
// (one with a checkpoint), starts over in one whose run never saved a step (killed early), and
// removes what it wrote again when `body` fails before its first checkpoint.
nlohmann::json NewRun(const std::string& run_dir, const std::function<nlohmann::json()>& body);
// Runs `body` (a resume) holding the run folder's lock.
nlohmann::json LockedRun(const std::string& run_dir, const std::function<nlohmann::json()>& body);

// An exclusive lock on a run folder (flock on DIR/.lock) for as long as the object lives: a
// second trainer on the same folder gets an Error naming it instead of interleaved checkpoints.
class RunFolderLock {
 public:
  explicit RunFolderLock(const std::string& run_dir);
  ~RunFolderLock();
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  int fd_ = -1;
};

// The config of a run folder that can be resumed (config.yaml and checkpoints/last.pt exist),
// with `overrides` applied.
Config ResumableConfig(const std::string& run_dir, const std::vector<std::string>& overrides);

// The trainer with the metrics, checkpoint, plot and progress hooks; on resume it first loads
// checkpoints/last.pt (model, optimiser, counters, RNG) onto `device`, where the task built its
// model (TrainingDevice's answer). Returns the final state. With `dp`, every rank trains and only
// rank 0 writes (checkpoints, metrics, plots, progress).
TrainState RunTrainer(TrainTask& task, torch::optim::Optimizer& optimizer, const OptimOptions& o,
                      const TrainOptions& t, const Config& cfg, const std::string& run_dir, bool resume,
                      DataParallel* dp, const torch::Device& device);

// A training run in the world the environment describes (train/launch.h): one process, or a rank
// of a data-parallel world. Rank 0 owns the run folder (new or resumed: `folder` is NewRun or
// LockedRun) and writes its files; every rank runs `body` with its DataParallel (null alone) and
// the training device (TrainingDevice, checked before any file is written).
nlohmann::json RunInWorld(const Config& cfg, const TrainOptions& t, const std::string& run_dir, bool resume,
                          const std::function<nlohmann::json(const std::string&, const std::function<nlohmann::json()>&)>& folder,
                          const std::function<nlohmann::json(DataParallel*, const torch::Device&)>& body);

}  // namespace graspvs
