#include "graspvs/models/grasp_codec.h"

#include <gtest/gtest.h>

#include <cmath>

namespace graspvs {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(GraspCodec, EncodesIntoUnitRangesAndDecodesBack) {
  const GraspTargetCodec codec{224};
  const GraspRect r{112, 56, 44.8, 22.4, 0.3};
  const auto t = codec.Encode(r);
  EXPECT_FLOAT_EQ(t[0], 0.0f);
  EXPECT_FLOAT_EQ(t[1], -0.5f);
  EXPECT_FLOAT_EQ(t[2], 0.4f);
  EXPECT_FLOAT_EQ(t[3], 0.2f);
  EXPECT_NEAR(t[4], 0.3 / (kPi / 2), 1e-6);
  const GraspRect back = codec.Decode(t.data());
  EXPECT_NEAR(back.x, r.x, 1e-4);
  EXPECT_NEAR(back.y, r.y, 1e-4);
  EXPECT_NEAR(back.w, r.w, 1e-4);
  EXPECT_NEAR(back.theta, r.theta, 1e-6);
}

TEST(GraspCodec, WrapsTheHalfTurn) {
  EXPECT_NEAR(WrapHalfTurn(kPi), 0, 1e-12);
  EXPECT_NEAR(WrapHalfTurn(0.75 * kPi), -0.25 * kPi, 1e-12);
  EXPECT_NEAR(WrapHalfTurn(-0.75 * kPi), 0.25 * kPi, 1e-12);
  EXPECT_NEAR(WrapHalfTurn(kPi / 2), -kPi / 2, 1e-12);  // [-pi/2, pi/2)
  const GraspTargetCodec codec{224};
  // A grasp and its half-turn encode to the same target.
  const auto a = codec.Encode({100, 100, 40, 20, 0.4});
  const auto b = codec.Encode({100, 100, 40, 20, 0.4 - kPi});
  EXPECT_NEAR(a[4], b[4], 1e-6);
  EXPECT_GE(a[4], -1.0f);
  EXPECT_LT(a[4], 1.0f);
}

}  // namespace
}  // namespace graspvs
