// The closed loop in simulation: an eye-in-hand camera over a planar scene, moved by the
// commanded camera twist through the SE(3) exponential at a fixed control period, with velocity
// saturation and optional actuation noise and latency. Each iteration renders the current view,
// asks a controller for the velocity, scales it by lambda (linear and angular gains apart, as the
// paper) and applies it. No LibTorch: controllers are functions.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "graspvs/data/vs_scene.h"
#include "graspvs/geometry/pose.h"

namespace graspvs {

struct RobotOptions {
  double period_s = 1.0 / 30;       // control period: one rendered frame and one command each
  double max_linear = 0.25;         // saturation of the commanded twist, m/s (norm of v)
  double max_angular_deg = 45;      // deg/s (norm of omega)
  double noise_linear = 0;          // actuation noise: SD of the executed twist, m/s per axis
  double noise_angular_deg = 0;     // deg/s per axis
  int latency_steps = 0;            // commands take effect this many periods later
  std::string Validate() const;     // "" or "robot.<key> ..."
};

struct ServoOptions {
  double lambda_linear = 1.0, lambda_angular = 1.0;
  // Stop when the L1 norm of the control signal (lambda * v, in cm/s and deg/s: the VS
  // network's units) falls below this, averaged over the last `stop_window` iterations (a learned
  // controller's output has a noise floor; the mean is what moves the camera).
  double stop_l1 = 0.05;
  int stop_window = 5;
  int max_iterations = 900;          // then: not converged
  double min_seconds = 0;            // no stop before this (a moving target: until it stops)
  double lost_fraction = 0.25;       // the target is lost when less of its box is in view
  std::string Validate() const;      // "" or "servo.<key> ..."
};

// A velocity controller: (desired image, current image, true dHc) -> camera twist v (m/s,
// rad/s, current camera frame) for lambda = 1. A learned controller ignores the true pose;
// PBVS reads only it.
using VsController = std::function<Twist(const cv::Mat& desired, const cv::Mat& current,
                                         const Eigen::Isometry3d& dHc)>;

// ViSP's PBVS law on the true relative pose: v = [-R^T t, -theta u] of cdMc.
VsController PbvsController();

// (f(desired, current) - f(current, desired)) / 2: with the two views swapped, the label is
// the same motion backwards (exactly -omega; -R v for the linear part, -v to first order), so
// the difference keeps what the network knows and cancels what it answers for any pair alike:
// its output for two identical views is exactly zero. Costs a second network run.
VsController Antisymmetrized(VsController f);

struct ServoStep {
  double t = 0;              // simulated seconds
  Pose6 pose{};              // camera pose before the command
  Twist v = Twist::Zero();   // the controller's output (lambda = 1)
  Twist u = Twist::Zero();   // the command sent: lambda * v, saturated
  double l1 = 0;             // L1 norm of the command in cm/s and deg/s
  std::array<double, 6> error{};  // pose - desired: x, y, z (mm), alpha, beta, gamma (deg, wrapped)
  double visible = 1;        // fraction of the object box in view
  double image_px = 0;       // ImageErrorPx: how far the view is from the desired one
};

struct ServoResult {
  bool converged = false;
  std::string stop_reason;   // "converged" | "max_iterations" | "target_lost"
  int iterations = 0;
  double sim_seconds = 0, wall_seconds = 0, render_ms = 0, controller_ms = 0, monitor_ms = 0;
  std::vector<ServoStep> steps;
  Pose6 final_pose{};
  std::array<double, 6> final_error{};
  double final_image_px = 0;
  cv::Mat desired_image, final_image;
  std::vector<cv::Mat> strip;  // |current - desired| at a few iterations, for the report
};

// Of a pose error as ServoStep::error holds it: the translation's norm (mm) and the largest
// angle (deg), the two numbers a final error is judged and summarised by.
double ErrorMm(const std::array<double, 6>& error);
double ErrorDeg(const std::array<double, 6>& error);

// Where the target is at simulated time t (for moving targets): the table's offset in the base
// frame; nullptr: static.
using TargetMotion = std::function<Eigen::Vector2d(double t)>;

// Called on every rendered frame (the grasp CNN's monitoring, in the paper); its time is timed.
using FrameMonitor = std::function<void(const cv::Mat& current, int iteration)>;

// Runs the loop from `start` towards `desired`. The desired image is the scene from `desired`
// (rendered once, without photometric variation); current frames carry `photo` variation: the
// lighting (brightness, offset, shadow) is the episode's, drawn from `seed`; the sensor noise is
// new each frame, drawn from (seed, iteration).
ServoResult RunServo(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& desired,
                     const Pose6& start, const VsController& controller, const RobotOptions& robot,
                     const ServoOptions& servo, const PhotometricOptions& photo, uint64_t seed,
                     const TargetMotion& motion = nullptr, const FrameMonitor& monitor = nullptr);

// "" or why a loop from `start` to `desired` over `scene` cannot be run (naming servo.desired or
// servo.start): the desired view must show at least half of the object box (Table 8's shows
// 80 %), the start view more of it than
// servo.lost_fraction.
std::string ServoPosesError(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& desired,
                            const Pose6& start, const ServoOptions& servo);

// The frame RunServo renders at `iteration` of the episode seeded `seed`: the episode's light,
// that iteration's sensor noise.
cv::Mat ServoFrame(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& pose,
                   const PhotometricOptions& photo, uint64_t seed, int iteration);

// The error in the image: the mean distance (px) between where the object box's four corners
// and centre appear from `pose` and from `desired`. For a plane, a sideways translation and a
// rotation about the orthogonal axis move the view alike (they differ only in the perspective
// terms, ~x^2/f), so a loop can reach a small image error with a larger pose error.
double ImageErrorPx(const PlanarScene& scene, const CameraIntrinsics& camera, const Pose6& pose, const Pose6& desired);

// pose - desired as x, y, z in mm and the three angles in degrees wrapped to (-180, 180].
std::array<double, 6> PoseError(const Pose6& pose, const Pose6& desired);

}  // namespace graspvs
