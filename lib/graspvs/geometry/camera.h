// The pinhole camera: intrinsics, projection of a base-frame point into a camera at a pose, and
// the back-projection of a pixel at a depth. One model for the renderer (data/vs_scene), the
// servo loop and the grasp benchmark (sim/). No LibTorch.
#pragma once

#include <Eigen/Core>
#include <string>

#include "graspvs/geometry/pose.h"

namespace graspvs {

struct CameraIntrinsics {
  int width = 640, height = 360;
  double fx = 460, fy = 460, cx = 320, cy = 180;
  std::string Validate() const;  // "" or "camera.<key> ..."

  Eigen::Matrix3d K() const;
};

// Projects a base-frame point into the camera at `pose` (camera frame: x right, y down, z ahead);
// false when it is not in front of the camera.
bool Project(const CameraIntrinsics& k, const Pose6& pose, const Eigen::Vector3d& p_base, Eigen::Vector2d* pixel);
// The base-frame point seen at pixel (u, v) at camera depth z (its camera-frame z).
Eigen::Vector3d BackProject(const CameraIntrinsics& k, const Pose6& pose, double u, double v, double depth);

}  // namespace graspvs
