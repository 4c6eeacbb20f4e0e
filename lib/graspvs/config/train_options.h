// The optim.*, train.* and augment.* keys, shared by the grasp and the VS training configs.
#pragma once

#include <cstdint>
#include <string>

#include "graspvs/config/config.h"
#include "graspvs/data/augment.h"
#include "graspvs/models/precision.h"

namespace graspvs {

struct OptimOptions {
  std::string name = "nadam";  // nadam | adam
  double lr = 0.002, beta1 = 0.9, beta2 = 0.999, eps = 1e-7, schedule_decay = 0.004;
  std::string lr_schedule = "constant";  // constant (the paper) | cosine: lr * (1 + cos(pi s / S)) / 2
  std::string Validate() const;          // "" or "optim.<key> ..."
};

struct TrainOptions {
  int epochs = 30;
  int batch_size = 144;
  int64_t max_steps = 0;  // 0: no limit
  int loader_workers = 1;
  int log_every = 10;
  int64_t checkpoint_every = 0;
  std::string select = "val";  // checkpoints/best.pt: val (the best validation score) | last (the last epoch)
  double collective_timeout_s = 300;  // data-parallel: meeting and every collective
  Precision precision = Precision::kFloat32;  // the training forward's (models/precision.h)
  std::string init = "";  // start from these weights (a .pt or a run folder of the same model); "": fresh
  std::string device = "cpu";  // cpu | cuda | cuda:N: where the model, its batches and the optimiser live
  std::string Validate() const;  // "" or "train.<key> ..."
};

// "cpu", "cuda" or "cuda:N" (N one or two digits): LibTorch's device names that train.device takes.
bool IsDeviceName(const std::string& name);

// Read and validated (a bad value is a ConfigError naming file, line and key).
OptimOptions ReadOptimOptions(const Config& c);
TrainOptions ReadTrainOptions(const Config& c);
// augment.*: the grasp CNN's crops and the VS pairs (each training config says what it refuses).
AugmentOptions ReadAugmentOptions(const Config& c);

}  // namespace graspvs
