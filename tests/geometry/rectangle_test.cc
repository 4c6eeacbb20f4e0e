#include "graspvs/geometry/rectangle.h"
#include "reference_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace graspvs {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Deg(double d) { return d * kPi / 180; }

Corners Axis(double x0, double y0, double x1, double y1) {  // axis-aligned box
  return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

// Independent reference: Boost.Geometry's polygon intersection and union areas.
using test::BoostJaccard;

TEST(Rectangle, FiveParamRoundTrip) {
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> pos(0, 640), len(1, 120), ang(-kPi + 1e-9, kPi);
  for (int i = 0; i < 1000; ++i) {
    const GraspRect r{pos(gen), pos(gen), len(gen), len(gen), ang(gen)};
    const GraspRect back = FromCorners(ToCorners(r));
    EXPECT_NEAR(back.x, r.x, 1e-9);
    EXPECT_NEAR(back.y, r.y, 1e-9);
    EXPECT_NEAR(back.w, r.w, 1e-9);
    EXPECT_NEAR(back.h, r.h, 1e-9);
    EXPECT_NEAR(back.theta, r.theta, 1e-9);
  }
}

TEST(Rectangle, CornersRoundTripAndConventions) {
  // A real Cornell label (pcd0100cpos.txt, first rectangle) in the canonical winding.
  const GraspRect r = FromCorners({{{253, 319.7}, {309, 324}, {307, 350}, {251, 345.7}}});
  EXPECT_NEAR(r.x, 280, 1e-9);
  EXPECT_NEAR(r.y, 334.85, 1e-9);
  EXPECT_NEAR(r.w, std::hypot(56, 4.3), 1e-9);              // p0 -> p1: the opening
  EXPECT_NEAR(r.h, std::hypot(2, 26), 1e-9);                // p1 -> p2: the plate
  EXPECT_NEAR(r.theta, std::atan2(4.3, 56), 1e-12);
  // Exact rectangle: corners -> 5-param -> corners is the identity.
  const Corners c = ToCorners({100, 50, 40, 20, Deg(30)});
  const Corners back = ToCorners(FromCorners(c));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(back[i].x, c[i].x, 1e-9);
    EXPECT_NEAR(back[i].y, c[i].y, 1e-9);
  }
  // theta = 0: p0 top-left, p1 top-right (y down), p2 bottom-right.
  const Corners z = ToCorners({10, 10, 4, 2, 0});
  EXPECT_DOUBLE_EQ(z[0].x, 8);
  EXPECT_DOUBLE_EQ(z[0].y, 9);
  EXPECT_DOUBLE_EQ(z[1].x, 12);
  EXPECT_DOUBLE_EQ(z[2].y, 11);
}

TEST(Angle, WrapsModulo180) {
  EXPECT_DOUBLE_EQ(AngleDiffDeg(89, -89), 2);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(-90, 90), 0);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(0, 180), 0);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(10, 190), 0);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(170, -170), 20);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(0, 90), 90);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(45, -45), 90);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(30, 0), 30);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(-179, 179), 2);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(360 + 5, 0), 5);
  // A rectangle turned by 180 degrees has the same angle under the rule.
  const Corners a = ToCorners({0, 0, 10, 5, Deg(80)});
  const Corners b = ToCorners({0, 0, 10, 5, Deg(80 - 180)});
  EXPECT_NEAR(AngleDiffDeg(AngleDeg(a), AngleDeg(b)), 0, 1e-9);
}

TEST(Jaccard, HandComputableCases) {
  const Corners sq = Axis(0, 0, 10, 10);
  EXPECT_DOUBLE_EQ(Jaccard(sq, sq), 1.0);                       // identical
  EXPECT_DOUBLE_EQ(Jaccard(sq, Axis(20, 0, 30, 10)), 0.0);      // disjoint
  EXPECT_DOUBLE_EQ(Jaccard(sq, Axis(10, 0, 20, 10)), 0.0);      // touching edge
  EXPECT_NEAR(Jaccard(sq, Axis(5, 0, 15, 10)), 50.0 / 150, 1e-12);  // half overlap: 1/3
  EXPECT_NEAR(Jaccard(sq, Axis(0, 0, 5, 10)), 0.5, 1e-12);      // contained half
  EXPECT_NEAR(Jaccard(sq, Axis(5, 5, 15, 15)), 25.0 / 175, 1e-12);  // quarter corner
  // Square and the same square turned 45 degrees about its centre: the octagon.
  // Intersection = s^2 * 2 (sqrt2 - 1) for side s; union = 2 s^2 - inter.
  const Corners rot = ToCorners({5, 5, 10, 10, Deg(45)});
  const double inter = 100 * 2 * (std::sqrt(2.0) - 1);
  EXPECT_NEAR(Jaccard(sq, rot), inter / (200 - inter), 1e-12);
  // Turning a square by 90 degrees gives the same region.
  EXPECT_NEAR(Jaccard(sq, ToCorners({5, 5, 10, 10, Deg(90)})), 1.0, 1e-12);
  // Same rectangle, corners in reverse order or the other winding: same region.
  const Corners rev{{sq[3], sq[2], sq[1], sq[0]}};
  EXPECT_DOUBLE_EQ(Jaccard(sq, rev), 1.0);
  // A 1e-3 px square inside a 1 px square.
  EXPECT_NEAR(Jaccard(Axis(0, 0, 1, 1), Axis(0.5, 0.5, 0.501, 0.501)), 1e-6, 1e-12);
}

TEST(Jaccard, DegenerateRectangles) {
  const Corners sq = Axis(0, 0, 10, 10);
  const Corners line = Axis(2, 2, 8, 2);    // zero height
  const Corners point = Axis(3, 3, 3, 3);   // a point
  EXPECT_DOUBLE_EQ(Jaccard(sq, line), 0.0);
  EXPECT_DOUBLE_EQ(Jaccard(line, sq), 0.0);
  EXPECT_DOUBLE_EQ(Jaccard(point, point), 0.0);  // 0 / 0 is defined as 0, never NaN
  EXPECT_DOUBLE_EQ(Jaccard(line, line), 0.0);
}

TEST(Jaccard, SymmetricAndMatchesBoostGeometry) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> pos(0, 60), len(0.01, 50), ang(-kPi, kPi);
  std::uniform_real_distribution<double> scale(0.001, 1000);
  double worst = 0;
  int overlapping = 0;
  for (int i = 0; i < 20000; ++i) {
    const double s = i % 4 == 0 ? scale(gen) : 1.0;  // also tiny and huge rectangles
    const Corners a = ToCorners({s * pos(gen), s * pos(gen), s * len(gen), s * len(gen), ang(gen)});
    const Corners b = ToCorners({s * pos(gen), s * pos(gen), s * len(gen), s * len(gen), ang(gen)});
    const double j = Jaccard(a, b);
    ASSERT_GE(j, 0.0);
    ASSERT_LE(j, 1.0);
    ASSERT_NEAR(j, Jaccard(b, a), 1e-12);
    const double ref = BoostJaccard(a, b);
    worst = std::max(worst, std::fabs(j - ref));
    overlapping += ref > 0;
  }
  EXPECT_LT(worst, 1e-6);  // measured 7.5e-7 (slivers of 1e-3-scale rectangles); contract: 1e-3
  EXPECT_GT(overlapping, 5000);  // the sample really exercises intersections
}

TEST(MatchGrasp, CornellRule) {
  const Corners label = ToCorners({100, 100, 40, 20, Deg(0)});
  // Same box, angle off by 29.99 deg: counts; by 30.01 deg: does not (less than 30).
  EXPECT_TRUE(MatchGrasp(ToCorners({100, 100, 40, 20, Deg(29.99)}), {label}).success);
  const GraspMatch at30 = MatchGrasp(ToCorners({100, 100, 40, 20, Deg(30.01)}), {label});
  EXPECT_FALSE(at30.success);
  EXPECT_DOUBLE_EQ(at30.best_jaccard, 0.0);  // no label within the angle limit
  // Turned by 180: same grasp.
  EXPECT_NEAR(MatchGrasp(ToCorners({100, 100, 40, 20, Deg(180)}), {label}).best_jaccard, 1, 1e-12);
  // Shifted so that J = 0.25 exactly: not above 0.25, so no success.
  // Overlap of width 40 - d in x: J = (40 - d) / (40 + d) = 0.25 -> d = 24.
  const GraspMatch edge = MatchGrasp(ToCorners({124, 100, 40, 20, 0}), {label});
  EXPECT_NEAR(edge.best_jaccard, 0.25, 1e-12);
  EXPECT_FALSE(edge.success);
  EXPECT_TRUE(MatchGrasp(ToCorners({123, 100, 40, 20, 0}), {label}).success);
  // The best over several labels, skipping the one at the wrong angle.
  const Corners wrong_angle = ToCorners({100, 100, 40, 20, Deg(90)});
  const Corners shifted = ToCorners({110, 100, 40, 20, 0});
  const GraspMatch m = MatchGrasp(label, {wrong_angle, shifted});
  EXPECT_NEAR(m.best_jaccard, 30.0 / 50, 1e-12);
  EXPECT_TRUE(m.success);
  // Why a miss missed: the nearest label centre over all labels (the wrong-angle one, 0 px away),
  // the smallest angle difference (the shifted one, 0 deg).
  EXPECT_NEAR(m.centre_px, 0, 1e-12);
  EXPECT_NEAR(m.angle_deg, 0, 1e-9);
  const GraspMatch far = MatchGrasp(ToCorners({103, 104, 40, 20, Deg(50)}), {wrong_angle, shifted});
  EXPECT_NEAR(far.centre_px, 5, 1e-9);   // to (100, 100)
  EXPECT_NEAR(far.angle_deg, 40, 1e-9);  // 50 against 90 and 0
  EXPECT_FALSE(far.success);
  EXPECT_DOUBLE_EQ(MatchGrasp(label, {}).centre_px, -1);
}

TEST(ToWindow, ShiftsAndScales) {
  const Corners c = ToWindow(Axis(100, 50, 132, 82), 100, 50, 0.7);
  EXPECT_DOUBLE_EQ(c[0].x, 0);
  EXPECT_DOUBLE_EQ(c[0].y, 0);
  EXPECT_NEAR(c[2].x, 22.4, 1e-12);
  EXPECT_NEAR(c[2].y, 22.4, 1e-12);
}

}  // namespace
}  // namespace graspvs
