#include "graspvs/data/grasp_codec.h"

#include <gtest/gtest.h>

#include <cmath>

#include "graspvs/common/error.h"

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

TEST(GraspCodec, HypothesesAreKRectanglesThenKScoresAndTheTopScoreAnswers) {
  GraspTargetCodec one{224, GraspAngle::kSinCos};
  EXPECT_EQ(one.Outputs(), 6);
  const float single[6] = {0.f, 0.f, 0.2f, 0.1f, 1.f, 0.f};
  EXPECT_EQ(one.Best(single), 0);
  GraspTargetCodec three{224, GraspAngle::kSinCos, 3};
  EXPECT_EQ(three.Dims(), 6);
  EXPECT_EQ(three.Outputs(), 21);
  // Rectangles centred at x' = -0.5, 0, 0.5; scores 0.1, 2, 2 (a tie: the first wins).
  float v[21] = {};
  for (int k = 0; k < 3; ++k) {
    v[6 * k] = -0.5f + 0.5f * k;
    v[6 * k + 2] = 0.2f;
    v[6 * k + 3] = 0.1f;
    v[6 * k + 4] = 1.f;
  }
  v[18] = 0.1f, v[19] = 2.f, v[20] = 2.f;
  EXPECT_EQ(three.Best(v), 1);
  EXPECT_NEAR(three.DecodeBest(v).x, 112, 1e-4);
  v[20] = 3.f;
  EXPECT_EQ(three.Best(v), 2);
  EXPECT_NEAR(three.DecodeBest(v).x, 168, 1e-4);
  EXPECT_NEAR(three.DecodeBest(v).w, 22.4, 1e-4);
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

TEST(GraspCodec, SinCosIsContinuousOverTheHalfTurn) {
  const GraspTargetCodec codec{224, GraspAngle::kSinCos};
  EXPECT_EQ(codec.Dims(), 6);
  const auto t = codec.Encode({112, 112, 40, 20, kPi / 6});
  EXPECT_NEAR(t[4], 0.5, 1e-6);               // cos 60 deg
  EXPECT_NEAR(t[5], std::sqrt(3.0) / 2, 1e-6);  // sin 60 deg
  EXPECT_NEAR(codec.Decode(t.data()).theta, kPi / 6, 1e-6);
  // +89 and -89 degrees are 2 degrees apart as grasps, and so are their targets (the theta
  // encoding puts them at opposite ends of its range).
  const double d = kPi / 180;
  const auto a = codec.Encode({100, 100, 40, 20, 89 * d}), b = codec.Encode({100, 100, 40, 20, -89 * d});
  EXPECT_NEAR(std::hypot(a[4] - b[4], a[5] - b[5]), 2 * std::sin(2 * d), 1e-5);
  const GraspTargetCodec paper{224};
  EXPECT_GT(std::fabs(paper.Encode({100, 100, 40, 20, 89 * d})[4] - paper.Encode({100, 100, 40, 20, -89 * d})[4]), 1.9);
  // The decoded angle reads modulo 180 degrees.
  const double back = codec.Decode(b.data()).theta;
  EXPECT_NEAR(std::remainder(back - (-89 * d), kPi), 0, 1e-6);
  EXPECT_THROW(GraspAngleFromString("degrees"), OptionError);
}

}  // namespace
}  // namespace graspvs
