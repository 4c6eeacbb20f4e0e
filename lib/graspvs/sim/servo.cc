#include "graspvs/sim/servo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>

#include "graspvs/common/rng.h"

namespace graspvs {

double ErrorMm(const std::array<double, 6>& e) { return std::hypot(e[0], e[1], e[2]); }
double ErrorDeg(const std::array<double, 6>& e) { return std::max({std::abs(e[3]), std::abs(e[4]), std::abs(e[5])}); }

namespace {
constexpr double kDeg = M_PI / 180;
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }
}  // namespace

std::string RobotOptions::Validate() const {
  if (!(period_s > 0 && period_s <= 1)) return "robot.period_s must be in (0, 1] s";
  if (!(max_linear > 0)) return "robot.max_linear must be > 0 m/s";
  if (!(max_angular_deg > 0)) return "robot.max_angular_deg must be > 0 deg/s";
  if (!(noise_linear >= 0) || !(noise_angular_deg >= 0)) return "robot.noise_linear and robot.noise_angular_deg must be >= 0";
  if (latency_steps < 0 || latency_steps > 100) return "robot.latency_steps must be in [0, 100]";
  return "";
}

std::string ServoOptions::Validate() const {
  if (!(lambda_linear > 0) || !(lambda_angular > 0)) return "servo.lambda_linear and servo.lambda_angular must be > 0";
  if (!(stop_l1 > 0)) return "servo.stop_l1 must be > 0";
  if (stop_window < 1) return "servo.stop_window must be >= 1";
  if (max_iterations < 1) return "servo.max_iterations must be >= 1";
  if (!(lost_fraction >= 0 && lost_fraction <= 1)) return "servo.lost_fraction must be in [0, 1]";
  if (!(min_seconds >= 0)) return "servo.motion_stop_s must be >= 0";
  return "";
}

VsController PbvsController() {
  return [](const cv::Mat&, const cv::Mat&, const Eigen::Isometry3d& dHc) { return VelocityLabel(dHc); };
}

VsController Antisymmetrized(VsController f) {
  return [f = std::move(f)](const cv::Mat& desired, const cv::Mat& current, const Eigen::Isometry3d& dHc) {
    return Twist(0.5 * (f(desired, current, dHc) - f(current, desired, dHc.inverse())));
  };
}

std::array<double, 6> PoseError(const Pose6& pose, const Pose6& desired) {
  std::array<double, 6> e{};
  for (int a = 0; a < 3; ++a) e[a] = 1000 * (pose[a] - desired[a]);
  for (int a = 3; a < 6; ++a) e[a] = std::remainder(pose[a] - desired[a], 360.0);
  return e;
}

double ImageErrorPx(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& pose, const Pose6& desired) {
  const cv::Rect2d& b = scene.object_box;
  const double us[5] = {b.x, b.x + b.width, b.x + b.width, b.x, b.x + b.width / 2};
  const double vs[5] = {b.y, b.y, b.y + b.height, b.y + b.height, b.y + b.height / 2};
  double sum = 0;
  for (int i = 0; i < 5; ++i) {
    Eigen::Vector2d p, q;
    const Eigen::Vector3d on_object = scene.ObjectAt(us[i], vs[i]);
    if (!Project(camera, pose, on_object, &p) || !Project(camera, desired, on_object, &q))
      return std::numeric_limits<double>::infinity();  // behind a camera
    sum += (p - q).norm();
  }
  return sum / 5;
}

std::string ServoPosesError(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& desired,
                            const Pose6& start, const ServoOptions& servo) {
  char buf[160];
  if (const double f = VisibleObjectFraction(scene, camera, desired); f < 0.5) {
    std::snprintf(buf, sizeof buf, "servo.desired shows %.0f %% of the object box: a desired view must show at least half of it", 100 * f);
    return buf;
  }
  if (const double f = VisibleObjectFraction(scene, camera, start); f < servo.lost_fraction) {
    std::snprintf(buf, sizeof buf, "servo.start shows %.0f %% of the object box, below servo.lost_fraction (%.0f %%): "
                  "the target is lost before the loop starts", 100 * f, 100 * servo.lost_fraction);
    return buf;
  }
  return "";
}

cv::Mat ServoFrame(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& pose,
                   const PhotometricOptions& photo, uint64_t seed, int iteration) {
  return RenderView(scene, camera, pose, photo, Rng::Derive(seed, 0x11647), Rng::Derive(seed, iteration));
}

ServoResult RunServo(const PlanarScene& scene0, const CameraIntrinsics& camera, const Pose6& desired0,
                     const Pose6& start, const VsController& controller, const RobotOptions& robot,
                     const ServoOptions& servo, const PhotometricOptions& photo, uint64_t seed,
                     const TargetMotion& motion, const FrameMonitor& monitor) {
  const auto wall0 = Clock::now();
  ServoResult r;
  r.desired_image = RenderView(scene0, camera, desired0, photo.WithoutVariation(), 0);
  Eigen::Isometry3d oHc = PoseToMatrix(start);
  Rng rng(Rng::Derive(seed, 0xC0FFEE));
  std::deque<Twist> pipeline(robot.latency_steps, Twist::Zero());  // commands in flight
  std::deque<double> recent;
  PlanarScene scene = scene0;
  const int strip_every = std::max(1, servo.max_iterations / 8);
  for (int i = 0; i < servo.max_iterations; ++i) {
    const double t = i * robot.period_s;
    // A moving target carries the table, and the desired pose (defined relative to it), along.
    Pose6 desired = desired0;
    if (motion) {
      const Eigen::Vector2d off = motion(t);
      scene.centre = scene0.centre + off;
      desired[0] += off.x();
      desired[1] += off.y();
    }
    ServoStep s;
    s.t = t;
    s.pose = MatrixToPose(oHc);
    s.error = PoseError(s.pose, desired);
    s.visible = VisibleObjectFraction(scene, camera, s.pose);
    s.image_px = ImageErrorPx(scene, camera, s.pose, desired);
    const auto t0 = Clock::now();
    // The episode's light holds; the sensor noise is new each frame.
    const cv::Mat current = ServoFrame(scene, camera, s.pose, photo, seed, i);
    const auto t1 = Clock::now();
    if (monitor) monitor(current, i);
    const auto t2 = Clock::now();
    s.v = controller(r.desired_image, current, RelativePose(PoseToMatrix(desired), oHc));
    const auto t3 = Clock::now();
    r.render_ms += Ms(t0, t1);
    r.monitor_ms += Ms(t1, t2);
    r.controller_ms += Ms(t2, t3);
    if (i % strip_every == 0 || i + 1 == servo.max_iterations) {
      cv::Mat diff;
      cv::absdiff(current, r.desired_image, diff);
      r.strip.push_back(diff);
    }
    // The command: gains, then saturation of each part's norm.
    Twist u;
    u.head<3>() = servo.lambda_linear * s.v.head<3>();
    u.tail<3>() = servo.lambda_angular * s.v.tail<3>();
    if (const double n = u.head<3>().norm(); n > robot.max_linear) u.head<3>() *= robot.max_linear / n;
    if (const double n = u.tail<3>().norm(); n > robot.max_angular_deg * kDeg) u.tail<3>() *= robot.max_angular_deg * kDeg / n;
    s.u = u;
    s.l1 = 100 * u.head<3>().lpNorm<1>() + u.tail<3>().lpNorm<1>() / kDeg;
    r.steps.push_back(s);
    r.final_image = current;
    recent.push_back(s.l1);
    if (static_cast<int>(recent.size()) > servo.stop_window) recent.pop_front();
    const double mean_l1 = std::accumulate(recent.begin(), recent.end(), 0.0) / recent.size();
    if (s.visible < servo.lost_fraction) {
      r.stop_reason = "target_lost";
      break;
    }
    if (static_cast<int>(recent.size()) == servo.stop_window && mean_l1 < servo.stop_l1 && t >= servo.min_seconds) {
      r.converged = true;
      r.stop_reason = "converged";
      break;
    }
    // The robot executes the command that reaches it now (latency), with actuation noise.
    pipeline.push_back(u);
    Twist executed = pipeline.front();
    pipeline.pop_front();
    for (int a = 0; a < 6; ++a)
      executed[a] += (a < 3 ? robot.noise_linear : robot.noise_angular_deg * kDeg) * rng.Normal();
    oHc = oHc * ExpSE3(executed * robot.period_s);
  }
  if (r.stop_reason.empty()) r.stop_reason = "max_iterations";
  r.iterations = static_cast<int>(r.steps.size());
  r.sim_seconds = r.iterations * robot.period_s;
  r.final_pose = r.steps.back().pose;
  r.final_error = r.steps.back().error;
  r.final_image_px = r.steps.back().image_px;
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - wall0).count();
  return r;
}

}  // namespace graspvs
