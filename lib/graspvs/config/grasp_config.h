// The typed, validated view of a grasp training config (the keys of defaults.cc). No LibTorch.
#pragma once

#include <cstdint>
#include <string>

#include "graspvs/config/config.h"
#include "graspvs/config/train_options.h"
#include "graspvs/data/augment.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/grasp_codec.h"
#include "graspvs/data/splits.h"
#include "graspvs/geometry/rectangle.h"
#include "graspvs/models/options.h"

namespace graspvs {

struct EvalOptions {
  SuccessRule rule;
  int overlays = 8;
  int latency_runs = 50;
  std::string Validate() const;  // "" or "eval.<key> ..."
};

struct GraspTrainConfig {
  uint64_t seed = 0;
  std::string data_root = "datasets/cornell-sample";
  std::string split_file;
  SplitOptions split;
  CropOptions crop;
  AugmentOptions augment;
  TestTimeAugment predict;  // predict.*: how a whole image is predicted
  ModelOptions model;
  GraspTargetCodec codec;  // from model.angle and crop.out_size
  OptimOptions optim;
  TrainOptions train;
  std::string loss = "mse";       // train.loss: mse (the paper's) | l1 (absolute errors of the rectangle)
  std::string target = "fixed";  // train.target: fixed | nearest | central
  // train.weight_*: each output group's weight in the loss's mean over outputs (all 1: plain MSE).
  double weight_position = 1, weight_size = 1, weight_angle = 1;
  // model.hypotheses > 1: the losers' share of the rectangle loss, and the scores' loss weight.
  double hypothesis_relax = 0.05, hypothesis_score_weight = 0.05;
  std::string hypothesis_assign = "winner";  // train.hypothesis_assign: winner | cell
  double hypothesis_score_quality = 0;       // train.hypothesis_score_quality: cell scores toward their fit
  double hypothesis_cover = 0;               // train.hypothesis_cover: cells also hold the grasps covering them
  int ensemble = 1;  // train.ensemble: models trained with seeds seed + k and averaged
  EvalOptions eval;
  // Every part's Validate() in the order of the keys, then what ties parts together.
  std::string Validate() const;
};

// Reads every key, then validates; a bad value is a ConfigError naming file, line and key.
GraspTrainConfig ReadGraspConfig(const Config& c);

}  // namespace graspvs
