#include "graspvs/geometry/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace graspvs {
namespace {

TEST(Camera, BackProjectionInvertsProjection) {
  const CameraIntrinsics k;
  const Pose6 pose = {0.288, 0.344, 0.532, 175.8, -5.5, 90.0};
  for (const auto& [u, v, z] : {std::tuple{320.0, 180.0, 0.5}, {10.5, 300.0, 0.4}, {600.0, 20.0, 1.2}}) {
    const Eigen::Vector3d p = BackProject(k, pose, u, v, z);
    Eigen::Vector2d px;
    ASSERT_TRUE(Project(k, pose, p, &px));
    EXPECT_NEAR(px.x(), u, 1e-9);
    EXPECT_NEAR(px.y(), v, 1e-9);
    EXPECT_NEAR((PoseToMatrix(pose).inverse() * p).z(), z, 1e-12);  // depth is camera z
  }
  // The principal point at depth z is z along the optical axis (the camera's third column).
  const Eigen::Isometry3d H = PoseToMatrix(pose);
  const Eigen::Vector3d on_axis = BackProject(k, pose, k.cx, k.cy, 0.7);
  EXPECT_NEAR((on_axis - (H.translation() + 0.7 * H.linear().col(2))).norm(), 0, 1e-12);
  // Behind the camera: no projection.
  Eigen::Vector2d px;
  EXPECT_FALSE(Project(k, pose, H.translation() - 0.3 * H.linear().col(2), &px));
  // K by hand.
  EXPECT_EQ(k.K()(0, 0), 460);
  EXPECT_EQ(k.K()(1, 2), 180);
  EXPECT_EQ(k.K()(2, 2), 1);
}

TEST(Camera, IntrinsicsValidate) {
  CameraIntrinsics k;
  EXPECT_EQ(k.Validate(), "");
  k.fx = 0;
  EXPECT_EQ(k.Validate(), "camera.fx and camera.fy must be > 0");
  k = {};
  k.cx = 700;
  EXPECT_EQ(k.Validate(), "camera.cx and camera.cy must lie inside the image");
}

}  // namespace
}  // namespace graspvs
