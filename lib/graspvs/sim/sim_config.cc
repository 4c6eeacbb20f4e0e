#include "graspvs/sim/sim_config.h"

#include <algorithm>
#include <cstdio>

#include "graspvs/config/vs_config.h"
#include "graspvs/data/vs_make.h"

namespace graspvs {

TargetMotion SimConfig::Motion() const {
  if (motion == "none") return nullptr;
  // The paper's moving target: moved abruptly, then at constant speed along y, then stopped.
  const Eigen::Vector2d jump = motion_jump;
  const double t_jump = motion_jump_s, speed = motion_speed_y, t_stop = motion_stop_s;
  return [=](double t) -> Eigen::Vector2d {
    if (t < t_jump) return Eigen::Vector2d::Zero();
    const double slide = speed * (std::min(t, std::max(t_stop, t_jump)) - t_jump);
    return jump + Eigen::Vector2d(0, slide);
  };
}

std::string SimConfig::Validate() const {
  for (const std::string& why : {robot.Validate(), servo.Validate()})
    if (!why.empty()) return why;
  if (controller != "cnn" && controller != "pbvs") return "servo.controller must be cnn or pbvs";
  if (motion != "none" && motion != "moving") return "servo.motion must be none or moving";
  if (motion == "moving") {
    if (!(motion_jump_s >= 0)) return "servo.motion_jump_s must be >= 0";
    if (!(motion_stop_s >= motion_jump_s)) return "servo.motion_stop_s must be >= servo.motion_jump_s";
  }
  for (const std::string& why : {photo.Validate(), camera.Validate(), table.Validate()})
    if (!why.empty()) return why;
  for (const auto& [key, pose] : {std::pair{"servo.desired", &desired}, {"servo.start", &start}}) {
    const Eigen::Isometry3d H = PoseToMatrix(*pose);
    if (!(H.translation().z() > 0) || !(H.linear().col(2).z() < -1e-3))
      return std::string(key) + " must look down at the table: above it (z > 0) with the optical axis towards it";
    if (!(H.translation().z() > table.relief_m + 0.05))
      return std::string(key) + " must be at least 5 cm above the object's top (scenes.relief_m " +
             std::to_string(table.relief_m) + " m): a camera at or below it cannot see the object as a grasp needs";
  }
  return "";
}

SimConfig ReadSimConfig(const Config& c) {
  SimConfig s;
  s.seed = c.Get<uint64_t>("seed");
  s.robot.period_s = c.Get<double>("robot.period_s");
  s.robot.max_linear = c.Get<double>("robot.max_linear");
  s.robot.max_angular_deg = c.Get<double>("robot.max_angular_deg");
  s.robot.noise_linear = c.Get<double>("robot.noise_linear");
  s.robot.noise_angular_deg = c.Get<double>("robot.noise_angular_deg");
  s.robot.latency_steps = c.Get<int>("robot.latency_steps");

  s.controller = c.Get<std::string>("servo.controller");
  s.antisymmetric = c.Get<bool>("servo.antisymmetric");
  s.servo.lambda_linear = c.Get<double>("servo.lambda_linear");
  s.servo.lambda_angular = c.Get<double>("servo.lambda_angular");
  s.servo.stop_l1 = c.Get<double>("servo.stop_l1");
  s.servo.stop_window = c.Get<int>("servo.stop_window");
  s.servo.max_iterations = c.Get<int>("servo.max_iterations");
  s.servo.lost_fraction = c.Get<double>("servo.lost_fraction");
  try {
    const VsSceneSpec spec = ParseSceneSpec(c.Get<std::string>("servo.scene"));
    s.scene_kind = spec.kind;
    s.scene_path = spec.path;
  } catch (const OptionError& e) {
    throw c.Invalid("servo.scene", e.what());
  }
  s.desired = ReadPoseKey(c, "servo.desired");
  s.start = ReadPoseKey(c, "servo.start");
  s.photometric = c.Get<bool>("servo.photometric");
  s.motion = c.Get<std::string>("servo.motion");
  const std::string jump = c.Get<std::string>("servo.motion_jump");
  if (std::sscanf(jump.c_str(), "%lf %lf", &s.motion_jump.x(), &s.motion_jump.y()) != 2)
    throw c.Invalid("servo.motion_jump", "must be two numbers 'dx dy' (m), got '" + jump + "'");
  s.motion_jump_s = c.Get<double>("servo.motion_jump_s");
  s.motion_speed_y = c.Get<double>("servo.motion_speed_y");
  s.motion_stop_s = c.Get<double>("servo.motion_stop_s");

  // The scene and camera as the VS dataset generator renders them (and none of its other keys).
  s.photo = ReadPhotometricOptions(c);
  if (!s.photometric) s.photo = s.photo.WithoutVariation();
  s.camera = ReadCameraOptions(c);
  s.table = ReadTableOptions(c);
  c.Check(s.Validate());
  // The experiment lasts until a moving target has stopped.
  if (s.motion == "moving") s.servo.min_seconds = s.motion_stop_s;
  return s;
}

}  // namespace graspvs
