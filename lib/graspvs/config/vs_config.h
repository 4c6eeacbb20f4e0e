// The typed, validated views of a config for the VS side: the dataset generator's keys
// (scenes, camera, poses, photometric) and a VS model's training keys. No LibTorch.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "graspvs/config/config.h"
#include "graspvs/config/train_options.h"
#include "graspvs/data/vs_dataset.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/data/vs_scene.h"
#include "graspvs/geometry/camera.h"
#include "graspvs/models/options.h"

namespace graspvs {

// A pose key ("x y z alpha beta gamma"); a bad value is the config's error for the key.
Pose6 ReadPoseKey(const Config& c, const std::string& key);

// True when model.name is a VS model (vs1..vs4): `graspvs train` and `eval` dispatch on it.
bool IsVsConfig(const Config& c);

// The rendering keys, each read and validated alone (the closed loop uses these and no more).
CameraIntrinsics ReadCameraOptions(const Config& c);        // camera.*
PhotometricOptions ReadPhotometricOptions(const Config& c);  // photometric.*
TableOptions ReadTableOptions(const Config& c);              // scenes.width_m, scenes.background

// The generator's keys (scenes, camera, poses, photometric).
VsMakeOptions ReadVsMakeOptions(const Config& c);

struct VsTrainConfig {
  uint64_t seed = 0;
  std::string data_root = "datasets/vs-quick";
  VsSplitOptions split;
  std::string model_name = "vs1";
  VsNetOptions model;
  std::array<double, 2> scale{100, 57.29577951308232};  // network output per m/s, per rad/s
  OptimOptions optim{"adam", 0.001};
  TrainOptions train{10, 32};
  // mse: the paper's loss. relative: sum over a pair's 6 outputs of (pred - label)^2, divided by
  // |label|^2 + loss_floor^2 (output units), so small displacements weigh as much as large ones.
  std::string loss = "mse";
  double loss_floor = 0.3;
  // augment.flip and the photometric keys, each pair's two views alike (data/vs_batches.h); the
  // grasp crops' rotation and scale would change the label and are refused.
  AugmentOptions augment;
  int latency_runs = 50;
  int64_t eval_max_pairs = 0, val_max_pairs = 2000;
  std::string Validate() const;
};
VsTrainConfig ReadVsTrainConfig(const Config& c);

}  // namespace graspvs
