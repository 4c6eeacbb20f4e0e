// A trainer with hooks (detectron2's TrainerBase + HookBase): the loop only steps the optimiser;
// checkpoints, validation, metrics, timing, progress and plots are hooks. A TrainTask supplies
// the model, the batches and the loss, so the grasp net and the VS nets share one trainer.
#pragma once

#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/train/val_score.h"

namespace graspvs {

class TrainTask {
 public:
  virtual ~TrainTask() = default;
  virtual std::shared_ptr<torch::nn::Module> model() = 0;
  virtual int64_t BatchesPerEpoch() const = 0;
  // Prepares the epoch's (seeded) order, starting at batch `first_batch` (for resume).
  virtual void BeginEpoch(int epoch, int64_t first_batch) = 0;
  // Forward on the next batch in train mode: the loss and the batch size; false at epoch end.
  virtual bool NextLoss(torch::Tensor* loss, int* batch_size) = 0;
  // Metrics on the validation split (eval mode). Must hold "val_loss"; "score" (higher is
  // better) selects checkpoints/best.pt. Without a validation split: no "score"
  // (HasValidationScore).
  virtual nlohmann::json Validate() = 0;
  // Seconds the last NextLoss() waited for data (0 if the loader kept ahead).
  virtual double LastDataWaitSeconds() const { return 0; }
};

// Everything the loop and its hooks share. Saved in checkpoints (the counters and best score).
struct TrainState {
  int64_t step = 0;             // optimiser steps done
  int epoch = 0;                // current epoch (0-based); == epochs when done
  int64_t batch_in_epoch = 0;   // batches of `epoch` done
  int epochs = 0;
  int64_t batches_per_epoch = 0;
  int64_t max_steps = 0;        // 0: no limit
  double best_score = -1e300;
  // Per step, set by the loop.
  double loss = 0;
  int batch_size = 0;
  double step_seconds = 0;      // wall time of the last step, data wait included
  double data_seconds = 0;      // of which waiting for the loader
  double sync_seconds = 0;      // and, data-parallel, in the collectives (waiting for the other ranks included)
  int world_size = 1;
  // Per epoch, set by the loop.
  double epoch_loss = 0;        // mean training loss of the epoch
  nlohmann::json val;           // the task's Validate() of the last epoch
  bool stopped_early = false;   // max_steps reached
};

class Trainer;
class DataParallel;

class Hook {
 public:
  virtual ~Hook() = default;
  virtual void BeforeTrain(Trainer&) {}
  virtual void AfterStep(Trainer&) {}
  virtual void AfterEpoch(Trainer&) {}
  virtual void AfterTrain(Trainer&) {}
};

class Trainer {
 public:
  Trainer(TrainTask& task, torch::optim::Optimizer& optimizer, int epochs, int64_t max_steps);
  void AddHook(std::unique_ptr<Hook> hook) { hooks_.push_back(std::move(hook)); }
  // Data-parallel: each step's gradients and loss are summed over the ranks before the optimiser
  // steps (the task's losses are its rank's share of the global batch's). Null: one process.
  void SetDataParallel(DataParallel* dp);
  void Train();

  TrainTask& task() { return task_; }
  torch::optim::Optimizer& optimizer() { return optimizer_; }
  TrainState& state() { return state_; }

 private:
  TrainTask& task_;
  torch::optim::Optimizer& optimizer_;
  TrainState state_;
  DataParallel* dp_ = nullptr;
  std::vector<std::unique_ptr<Hook>> hooks_;
};

}  // namespace graspvs
