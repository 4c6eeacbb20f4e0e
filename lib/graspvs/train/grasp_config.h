// The typed, validated view of a grasp training config (the keys of defaults.cc).
#pragma once

#include <cstdint>
#include <string>

#include "graspvs/data/augment.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/grasp_codec.h"
#include "graspvs/data/splits.h"
#include "graspvs/geometry/rectangle.h"
#include "graspvs/models/options.h"
#include "graspvs/train/config.h"

namespace graspvs {

struct OptimOptions {
  std::string name = "nadam";  // nadam | adam
  double lr = 0.002, beta1 = 0.9, beta2 = 0.999, eps = 1e-7, schedule_decay = 0.004;
  std::string lr_schedule = "constant";  // constant (the paper) | cosine: lr * (1 + cos(pi s / S)) / 2
  std::string Validate() const;
};

struct TrainOptions {
  int epochs = 30;
  int batch_size = 144;
  int64_t max_steps = 0;  // 0: no limit
  int loader_workers = 1;
  int log_every = 10;
  int64_t checkpoint_every = 0;
  std::string Validate() const;
};

struct EvalOptions {
  SuccessRule rule;
  int overlays = 8;
  int latency_runs = 50;
  std::string Validate() const;
};

struct GraspTrainConfig {
  uint64_t seed = 0;
  std::string data_root;
  std::string split_file;
  SplitOptions split;
  CropOptions crop;
  AugmentOptions augment;
  ModelOptions model;
  GraspTargetCodec codec;  // from model.angle and crop.out_size
  OptimOptions optim;
  TrainOptions train;
  std::string target = "fixed";  // train.target: fixed | nearest
  EvalOptions eval;
};

// The optim.* and train.* keys, shared by the grasp and VS configs.
OptimOptions ReadOptimOptions(const Config& c);
TrainOptions ReadTrainOptions(const Config& c);

// Reads and validates every key; a bad value is a ConfigError naming file, line and key.
GraspTrainConfig ReadGraspConfig(const Config& c);

}  // namespace graspvs
