// Grasp rectangles (DESIGN.md conventions), exact rotated-rectangle Jaccard and the Cornell
// success rule. No LibTorch, no OpenCV: plain doubles, so every layer can use it.
//
// Corners p0..p3 are image pixels (x right, y down). Edge p0->p1 is the gripper opening w,
// edge p1->p2 the plate size h, theta = atan2(y1 - y0, x1 - x0), centre = mean of the corners.
#pragma once

#include <array>
#include <vector>

namespace graspvs {

struct Point2 {
  double x = 0, y = 0;
};

using Corners = std::array<Point2, 4>;

// The 5-parameter form. theta is in radians here; user-facing output prints degrees.
struct GraspRect {
  double x = 0, y = 0, w = 0, h = 0, theta = 0;
};

GraspRect FromCorners(const Corners& c);
// Corners in the canonical winding: p1 - p0 = w (cos, sin), p2 - p1 = h (-sin, cos).
// A labelled rectangle wound the other way maps to the same region with its corners relabelled.
Corners ToCorners(const GraspRect& r);

// theta of a corner list, in degrees.
double AngleDeg(const Corners& c);
// |a - b| modulo 180 degrees, in [0, 90]: a grasp and its 180-degree turn are the same grasp.
double AngleDiffDeg(double a_deg, double b_deg);

// Signed area (shoelace); positive when counter-clockwise in x-right, y-up axes.
double SignedArea(const std::vector<Point2>& poly);
// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
std::vector<Point2> ConvexHull(std::vector<Point2> pts);
// Exact area of the intersection of two convex polygons (Sutherland-Hodgman clipping).
double ConvexIntersectionArea(const std::vector<Point2>& a, const std::vector<Point2>& b);

// Intersection over union of the two quadrilaterals' regions (exact polygon areas, no raster).
// A quadrilateral is taken as its convex hull, so corner order and winding do not matter.
// Two zero-area rectangles have Jaccard 0.
double Jaccard(const Corners& a, const Corners& b);

// The Cornell rule: a prediction is correct if, for at least one labelled rectangle, the angle
// differs by less than max_angle_deg and the Jaccard index is above min_jaccard.
struct SuccessRule {
  double max_angle_deg = 30.0;
  double min_jaccard = 0.25;
};

struct GraspMatch {
  double best_jaccard = 0;  // largest Jaccard over labels within the angle limit; 0 if none
  bool success = false;     // best_jaccard > rule.min_jaccard
  // Why a miss missed: the distance from the prediction's centre to the nearest label's centre
  // (px), and the smallest angle difference to any label (deg); -1 without labels.
  double centre_px = -1;
  double angle_deg = -1;
};

GraspMatch MatchGrasp(const Corners& pred, const std::vector<Corners>& labels,
                      const SuccessRule& rule = {});

// Corners moved into a crop window at (ox, oy) and scaled: p' = (p - o) * scale.
Corners ToWindow(const Corners& c, double ox, double oy, double scale);

}  // namespace graspvs
