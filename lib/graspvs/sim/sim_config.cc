#include "graspvs/sim/sim_config.h"

#include <algorithm>
#include <cstdio>

#include "graspvs/data/vs_make.h"
#include "graspvs/train/vs_config.h"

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


SimConfig ReadSimConfig(const Config& c) {
  SimConfig s;
  s.seed = c.Get<uint64_t>("seed");
  s.robot.period_s = c.Get<double>("robot.period_s");
  s.robot.max_linear = c.Get<double>("robot.max_linear");
  s.robot.max_angular_deg = c.Get<double>("robot.max_angular_deg");
  s.robot.noise_linear = c.Get<double>("robot.noise_linear");
  s.robot.noise_angular_deg = c.Get<double>("robot.noise_angular_deg");
  s.robot.latency_steps = c.Get<int>("robot.latency_steps");
  c.Check(s.robot.Validate());

  s.controller = c.Get<std::string>("servo.controller");
  if (s.controller != "cnn" && s.controller != "pbvs") throw c.Invalid("servo.controller", "must be cnn or pbvs");
  s.antisymmetric = c.Get<bool>("servo.antisymmetric");
  s.servo.lambda_linear = c.Get<double>("servo.lambda_linear");
  s.servo.lambda_angular = c.Get<double>("servo.lambda_angular");
  s.servo.stop_l1 = c.Get<double>("servo.stop_l1");
  s.servo.stop_window = c.Get<int>("servo.stop_window");
  s.servo.max_iterations = c.Get<int>("servo.max_iterations");
  s.servo.lost_fraction = c.Get<double>("servo.lost_fraction");
  c.Check(s.servo.Validate());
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
  if (s.motion != "none" && s.motion != "moving") throw c.Invalid("servo.motion", "must be none or moving");
  const std::string jump = c.Get<std::string>("servo.motion_jump");
  if (std::sscanf(jump.c_str(), "%lf %lf", &s.motion_jump.x(), &s.motion_jump.y()) != 2)
    throw c.Invalid("servo.motion_jump", "must be two numbers 'dx dy' (m), got '" + jump + "'");
  s.motion_jump_s = c.Get<double>("servo.motion_jump_s");
  s.motion_speed_y = c.Get<double>("servo.motion_speed_y");
  s.motion_stop_s = c.Get<double>("servo.motion_stop_s");
  if (s.motion == "moving") {
    if (!(s.motion_jump_s >= 0)) throw c.Invalid("servo.motion_jump_s", "must be >= 0");
    if (!(s.motion_stop_s >= s.motion_jump_s)) throw c.Invalid("servo.motion_stop_s", "must be >= servo.motion_jump_s");
    s.servo.min_seconds = s.motion_stop_s;  // the experiment lasts until the target has stopped
  }

  // The scene and camera as the VS dataset generator sees them.
  const VsMakeOptions m = ReadVsMakeOptions(c);
  s.photo = s.photometric ? m.photo : m.photo.WithoutVariation();
  s.camera = m.camera;
  s.width_m = m.width_m;
  s.background = m.background;
  return s;
}

}  // namespace graspvs
