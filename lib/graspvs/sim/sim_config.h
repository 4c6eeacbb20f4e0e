// The typed, validated view of a config's closed-loop keys (robot.*, servo.*). No LibTorch.
#pragma once

#include <string>

#include "graspvs/data/vs_scene.h"
#include "graspvs/sim/servo.h"
#include "graspvs/config/config.h"
#include "graspvs/geometry/camera.h"

namespace graspvs {

struct SimConfig {
  uint64_t seed = 0;
  RobotOptions robot;
  ServoOptions servo;
  std::string controller = "cnn";
  bool antisymmetric = false;  // cnn: run the network both ways round (sim/servo.h, Antisymmetrized)
  SceneKind scene_kind = SceneKind::kSingle;
  std::string scene_path = "datasets/cornell-sample/pcd0150r.png";
  Pose6 desired{0.288, 0.344, 0.532, 175.8, -5.5, 90.0}, start{0.338, 0.294, 0.562, 178.8, -3.5, 93.0};
  bool photometric = true;
  PhotometricOptions photo;  // of the current frames: without variation unless photometric
  CameraIntrinsics camera;
  TableOptions table;  // scenes.width_m, scenes.background: the photo on the table
  std::string motion = "none";
  Eigen::Vector2d motion_jump{0.03, 0};
  double motion_jump_s = 1, motion_speed_y = 0.02, motion_stop_s = 4;

  TargetMotion Motion() const;  // nullptr when static
  std::string Validate() const;  // "" or "<key> ...": every part, then what ties them together
};
SimConfig ReadSimConfig(const Config& c);

}  // namespace graspvs
