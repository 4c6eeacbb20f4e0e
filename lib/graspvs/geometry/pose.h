// Camera poses and visual-servoing velocity labels (DESIGN.md conventions, ViSP's vocabulary).
//
// Pose [x, y, z, alpha, beta, gamma]: camera position in the robot base frame (m) and Tait-Bryan
// angles (deg), extrinsic x-y-z: R = Rz(gamma) * Ry(beta) * Rx(alpha) (the Kinova convention).
// Relative pose dHc = inverse(0Hd) * 0Hc = (R, t). Velocity label v = [-lambda R^T t,
// -lambda theta*u], in the current camera frame. Camera motion: 0Hc <- 0Hc * exp(v * dt).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace graspvs {

using Pose6 = std::array<double, 6>;     // x, y, z (m), alpha, beta, gamma (deg)
using Twist = Eigen::Matrix<double, 6, 1>;  // v (m/s), omega (rad/s), camera frame

Eigen::Isometry3d PoseToMatrix(const Pose6& p);
// The inverse of PoseToMatrix; at gimbal lock (beta = +-90 deg) alpha is set to 0.
Pose6 MatrixToPose(const Eigen::Isometry3d& H);
// "x y z alpha beta gamma" (spaces and/or commas, optional brackets). Throws OptionError.
Pose6 ParsePose(const std::string& text, const std::string& what);
// (ParsePose checks the form only; callers that take a pose from outside check its range too.)
// The physical range of a pose: |x|, |y|, |z| <= kMaxPositionM metres, each angle within
// +-kMaxAngleDeg degrees (past those a pose is a typo or garbage, and the trigonometry loses
// every digit). "" when inside, else what is outside ("x = 1e+308 m is outside +-100 m").
inline constexpr double kMaxPositionM = 100, kMaxAngleDeg = 3600;
std::string PoseRangeError(const Pose6& p);

// dHc = inverse(0Hd) * 0Hc: the current camera in the desired camera's frame.
Eigen::Isometry3d RelativePose(const Eigen::Isometry3d& oHd, const Eigen::Isometry3d& oHc);

// theta * u of a rotation: robust at theta = 0 and near pi, never NaN (Eigen's quaternion path).
Eigen::Vector3d ThetaU(const Eigen::Matrix3d& R);

// v = [-lambda R^T t, -lambda theta*u] for dHc = (R, t).
Twist VelocityLabel(const Eigen::Isometry3d& dHc, double lambda = 1.0);

// The SE(3) exponential of a twist in the moving frame: oHc * ExpSE3(v * dt) moves the camera.
Eigen::Isometry3d ExpSE3(const Twist& xi);

// The camera at `p` turned about the base-frame point `pivot` by `ax_deg` then `ay_deg` about
// its own x and y axes (an orbit): the pivot keeps its camera-frame coordinates, so a viewed
// point stays where the image shows it while the camera moves and turns.
Pose6 OrbitAbout(const Pose6& p, const Eigen::Vector3d& pivot, double ax_deg, double ay_deg);

// Where the optical axis of the camera at `p` meets the table plane z = 0; false when it points
// away from the table.
bool ViewedTablePoint(const Pose6& p, Eigen::Vector3d* point);

}  // namespace graspvs
