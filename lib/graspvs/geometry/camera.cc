#include "graspvs/geometry/camera.h"

#include <Eigen/Geometry>

namespace graspvs {

std::string CameraIntrinsics::Validate() const {
  if (width < 16 || height < 16) return "camera.width and camera.height must be >= 16 px";
  if (!(fx > 0) || !(fy > 0)) return "camera.fx and camera.fy must be > 0";
  if (!(cx > 0 && cx < width) || !(cy > 0 && cy < height))
    return "camera.cx and camera.cy must lie inside the image";
  return "";
}

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d m;
  m << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return m;
}

bool Project(const CameraIntrinsics& k, const Pose6& pose, const Eigen::Vector3d& p_base, Eigen::Vector2d* pixel) {
  const Eigen::Vector3d pc = PoseToMatrix(pose).inverse() * p_base;
  if (pc.z() <= 1e-6) return false;
  *pixel = {k.fx * pc.x() / pc.z() + k.cx, k.fy * pc.y() / pc.z() + k.cy};
  return true;
}

Eigen::Vector3d BackProject(const CameraIntrinsics& k, const Pose6& pose, double u, double v, double depth) {
  const Eigen::Vector3d pc((u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth);
  return PoseToMatrix(pose) * pc;
}

}  // namespace graspvs
