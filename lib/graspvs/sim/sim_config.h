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
  std::string scene_path;
  Pose6 desired{}, start{};
  bool photometric = true;
  PhotometricOptions photo;  // of the current frames: without variation unless photometric
  CameraIntrinsics camera;
  TableOptions table;  // scenes.width_m, scenes.background: the photo on the table
  std::string motion = "none";
  Eigen::Vector2d motion_jump{0, 0};
  double motion_jump_s = 1, motion_speed_y = 0, motion_stop_s = 0;

  TargetMotion Motion() const;  // nullptr when static
  std::string Validate() const;  // "" or "<key> ...": every part, then what ties them together
};
SimConfig ReadSimConfig(const Config& c);

}  // namespace graspvs
