#include "graspvs/geometry/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "graspvs/common/error.h"

namespace graspvs {
namespace {

constexpr double kPi = 3.14159265358979323846;

Pose6 RandomPose(std::mt19937& gen, double pos_sd, double ang_sd) {
  std::normal_distribution<double> n(0, 1);
  // Around the paper's reference pose (0.288 m, 0.344 m, 0.532 m, 175.8, -5.5, 90.0 deg).
  return {0.288 + pos_sd * n(gen), 0.344 + pos_sd * n(gen), 0.532 + pos_sd * n(gen),
          175.8 + ang_sd * n(gen), -5.5 + ang_sd * n(gen), 90.0 + ang_sd * n(gen)};
}

TEST(Pose, ConventionIsExtrinsicXYZ) {
  // gamma = 90 deg about z: the camera's x axis points along the base's y.
  const Eigen::Isometry3d H = PoseToMatrix({1, 2, 3, 0, 0, 90});
  EXPECT_TRUE((H.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(H.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  // R = Rz(g) Ry(b) Rx(a): compose by hand.
  const Eigen::Matrix3d R = PoseToMatrix({0, 0, 0, 10, 20, 30}).linear();
  const Eigen::Matrix3d ref = (Eigen::AngleAxisd(30 * kPi / 180, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(10 * kPi / 180, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  EXPECT_TRUE(R.isApprox(ref, 1e-12));
}

TEST(Pose, MatrixRoundTrip) {
  std::mt19937 gen(1);
  for (int i = 0; i < 1000; ++i) {
    const Pose6 p = RandomPose(gen, 0.1, 5);
    const Pose6 q = MatrixToPose(PoseToMatrix(p));
    // Same rotation and translation (angles may differ by 360 deg).
    EXPECT_TRUE(PoseToMatrix(q).isApprox(PoseToMatrix(p), 1e-10));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(q[k], p[k], 1e-12);
  }
  // Gimbal lock: still the same matrix.
  const Pose6 lock{0, 0, 0, 30, 90, 10};
  EXPECT_TRUE(PoseToMatrix(MatrixToPose(PoseToMatrix(lock))).isApprox(PoseToMatrix(lock), 1e-9));
}

TEST(Pose, ThetaURobustAtZeroAndPi) {
  EXPECT_EQ(ThetaU(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
  const Eigen::Vector3d tiny = ThetaU(Eigen::AngleAxisd(1e-12, Eigen::Vector3d::UnitY()).toRotationMatrix());
  EXPECT_TRUE(tiny.allFinite());
  EXPECT_NEAR(tiny.y(), 1e-12, 1e-15);
  for (double eps : {0.0, 1e-9, 1e-6}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -0.5).normalized();
    const Eigen::Vector3d tu = ThetaU(Eigen::AngleAxisd(kPi - eps, axis).toRotationMatrix());
    ASSERT_TRUE(tu.allFinite()) << eps;
    EXPECT_NEAR(tu.norm(), kPi - eps, 1e-6);
    EXPECT_NEAR(std::fabs(tu.normalized().dot(axis)), 1.0, 1e-6);  // +-axis: same at pi
  }
  std::mt19937 gen(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(gen), u(gen), u(gen)).normalized();
    const double th = (u(gen) + 1) * 1.5;  // [0, 3] rad
    const Eigen::Vector3d tu = ThetaU(Eigen::AngleAxisd(th, axis).toRotationMatrix());
    EXPECT_TRUE(tu.isApprox(th * axis, 1e-9));
    EXPECT_TRUE(ThetaU(Eigen::AngleAxisd(th, axis).toRotationMatrix().transpose()).isApprox(-tu, 1e-9));
  }
}

TEST(Pose, LabelIdentitiesAndInverseConsistency) {
  std::mt19937 gen(3);
  for (int i = 0; i < 200; ++i) {
    const auto oHd = PoseToMatrix(RandomPose(gen, 0.08, 5));
    const auto oHc = PoseToMatrix(RandomPose(gen, 0.08, 5));
    EXPECT_TRUE(VelocityLabel(RelativePose(oHd, oHd)).isZero(1e-12));
    const auto dHc = RelativePose(oHd, oHc), cHd = RelativePose(oHc, oHd);
    EXPECT_TRUE((dHc * cHd).matrix().isIdentity(1e-12));
    // The label's rotation part of the reverse pair is the rotated opposite: R * (-theta u).
    const Twist v = VelocityLabel(dHc), w = VelocityLabel(cHd);
    EXPECT_TRUE(w.tail<3>().isApprox(-dHc.linear() * v.tail<3>(), 1e-9));
    EXPECT_TRUE(VelocityLabel(dHc, 0.5).isApprox(0.5 * v, 1e-12));
  }
  // A pure translation along the desired camera's z: the label points back along -z.
  const Twist v = VelocityLabel(RelativePose(PoseToMatrix({0, 0, 0, 0, 0, 0}), PoseToMatrix({0, 0, 0.1, 0, 0, 0})));
  EXPECT_NEAR(v[2], -0.1, 1e-12);
  EXPECT_NEAR(v.norm(), 0.1, 1e-12);
}

TEST(Pose, ExpSE3) {
  Twist xi;
  xi << 0.1, -0.2, 0.3, 0, 0, 0;
  EXPECT_TRUE(ExpSE3(xi).translation().isApprox(xi.head<3>(), 1e-15));
  xi << 0.1, -0.2, 0.3, 0.4, -0.1, 0.2;
  EXPECT_TRUE((ExpSE3(xi) * ExpSE3(-xi)).matrix().isIdentity(1e-12));
  EXPECT_TRUE((ExpSE3(xi / 2) * ExpSE3(xi / 2)).matrix().isApprox(ExpSE3(xi).matrix(), 1e-12));
  EXPECT_TRUE(ThetaU(ExpSE3(xi).linear()).isApprox(xi.tail<3>(), 1e-12));
  // Tiny rotations take the series branch: V v = v + (w x v) / 2 + O(w^2).
  const Twist small = xi * 1e-8;
  const Eigen::Vector3d expect =
      small.head<3>() + 0.5 * small.tail<3>().cross(small.head<3>());
  EXPECT_TRUE(ExpSE3(small).translation().isApprox(expect, 1e-12));
  for (double scale : {0.99e-6, 1.01e-6}) {  // both sides of the series / closed-form switch
    const Twist z = xi * scale;
    const Eigen::Vector3d v = z.head<3>(), w = z.tail<3>();
    const Eigen::Vector3d second = v + w.cross(v) / 2 + w.cross(w.cross(v)) / 6;
    EXPECT_TRUE(ExpSE3(z).translation().isApprox(second, 1e-12)) << scale;
  }
}

TEST(Pose, ApplyingTheLabelConvergesToTheDesiredPose) {
  std::mt19937 gen(4);
  for (int trial = 0; trial < 50; ++trial) {
    const auto oHd = PoseToMatrix(RandomPose(gen, 0.08, 5));
    auto oHc = PoseToMatrix(RandomPose(gen, 0.08, 5));
    for (int k = 0; k < 400; ++k) oHc = oHc * ExpSE3(VelocityLabel(RelativePose(oHd, oHc)) * 0.05);
    const auto dHc = RelativePose(oHd, oHc);
    EXPECT_LT(dHc.translation().norm(), 1e-8) << trial;
    EXPECT_LT(ThetaU(dHc.linear()).norm(), 1e-8) << trial;
  }
}

TEST(Pose, AnOrbitKeepsTheViewedPointWhereTheCameraSeesIt) {
  // Straight down from 0.5 m: a turn of 10 deg about the camera's y axis swings it to -x.
  Eigen::Vector3d p;
  ASSERT_TRUE(ViewedTablePoint({0.1, 0.2, 0.5, 180, 0, 0}, &p));
  EXPECT_LT((p - Eigen::Vector3d(0.1, 0.2, 0)).norm(), 1e-12);
  EXPECT_FALSE(ViewedTablePoint({0.1, 0.2, 0.5, 0, 0, 0}, &p));  // looking up
  EXPECT_FALSE(ViewedTablePoint({0.1, 0.2, -0.5, 180, 0, 0}, &p));  // under the table
  const Pose6 o = OrbitAbout({0, 0, 0.5, 180, 0, 0}, Eigen::Vector3d::Zero(), 0, 10);
  EXPECT_NEAR(o[0], -0.5 * std::sin(10 * kPi / 180), 1e-12);
  EXPECT_NEAR(o[1], 0, 1e-12);
  EXPECT_NEAR(o[2], 0.5 * std::cos(10 * kPi / 180), 1e-12);
  std::mt19937 gen(7);
  std::normal_distribution<double> n(0, 6);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose6 c = RandomPose(gen, 0.08, 5);
    Eigen::Vector3d pivot;
    ASSERT_TRUE(ViewedTablePoint(c, &pivot));
    const double ax = n(gen), ay = n(gen);
    const Pose6 turned = OrbitAbout(c, pivot, ax, ay);
    const auto oHc = PoseToMatrix(c), oHt = PoseToMatrix(turned);
    // The pivot keeps its camera coordinates (on the optical axis, at the same depth) ...
    EXPECT_LT((oHt.inverse() * pivot - oHc.inverse() * pivot).norm(), 1e-12) << trial;
    // ... and the camera turned by Rx(ax) Ry(ay) in its own frame.
    const Eigen::Matrix3d Rc = (Eigen::AngleAxisd(ax * kPi / 180, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(ay * kPi / 180, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
    EXPECT_LT((oHc.linear().transpose() * oHt.linear() - Rc).norm(), 1e-12) << trial;
  }
}

TEST(Pose, ParsePose) {
  const Pose6 q = ParsePose("0.288 0.344 0.532 175.8 -5.5 90", "--desired");
  EXPECT_DOUBLE_EQ(q[0], 0.288);
  EXPECT_DOUBLE_EQ(q[5], 90);
  const Pose6 r = ParsePose("[0.288, 0.344, 0.532, 175.8, -5.5, 90.0]", "--desired");
  EXPECT_DOUBLE_EQ(r[3], 175.8);
  EXPECT_THROW(ParsePose("1 2 3", "--desired"), OptionError);
  EXPECT_THROW(ParsePose("1 2 3 4 5 6 7", "--desired"), OptionError);
  EXPECT_THROW(ParsePose("1 2 3 4 5 nan", "--desired"), OptionError);
  try {
    ParsePose("1 2 x", "--current");
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()), "--current: expected 6 numbers 'x y z alpha beta gamma', got '1 2 x'");
  }
}

}  // namespace
}  // namespace graspvs
