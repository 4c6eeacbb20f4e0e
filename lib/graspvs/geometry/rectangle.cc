#include "graspvs/geometry/rectangle.h"

#include <algorithm>
#include <cmath>

namespace graspvs {

namespace {
constexpr double kPi = 3.14159265358979323846;

double Cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}
}  // namespace

GraspRect FromCorners(const Corners& c) {
  GraspRect r;
  for (const auto& p : c) {
    r.x += p.x / 4;
    r.y += p.y / 4;
  }
  r.w = std::hypot(c[1].x - c[0].x, c[1].y - c[0].y);
  r.h = std::hypot(c[2].x - c[1].x, c[2].y - c[1].y);
  r.theta = std::atan2(c[1].y - c[0].y, c[1].x - c[0].x);
  return r;
}

Corners ToCorners(const GraspRect& r) {
  const double ux = std::cos(r.theta), uy = std::sin(r.theta);  // opening direction
  const double nx = -uy, ny = ux;                                 // plate direction
  const double a = r.w / 2, b = r.h / 2;
  return {{{r.x - a * ux - b * nx, r.y - a * uy - b * ny},
           {r.x + a * ux - b * nx, r.y + a * uy - b * ny},
           {r.x + a * ux + b * nx, r.y + a * uy + b * ny},
           {r.x - a * ux + b * nx, r.y - a * uy + b * ny}}};
}

double AngleDeg(const Corners& c) {
  return std::atan2(c[1].y - c[0].y, c[1].x - c[0].x) * 180.0 / kPi;
}

double AngleDiffDeg(double a_deg, double b_deg) {
  double d = std::fmod(std::fabs(a_deg - b_deg), 180.0);
  return std::min(d, 180.0 - d);
}

double SignedArea(const std::vector<Point2>& poly) {
  double s = 0;
  for (size_t i = 0, n = poly.size(); i < n; ++i) {
    const Point2& p = poly[i];
    const Point2& q = poly[(i + 1) % n];
    s += p.x * q.y - q.x * p.y;
  }
  return s / 2;
}

std::vector<Point2> ConvexHull(std::vector<Point2> pts) {
  std::sort(pts.begin(), pts.end(),
            [](const Point2& a, const Point2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (pts.size() < 3) return pts;
  std::vector<Point2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {  // lower hull
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

double ConvexIntersectionArea(const std::vector<Point2>& a, const std::vector<Point2>& b) {
  if (a.size() < 3 || b.size() < 3) return 0;
  // Clip a by every edge of b; both counter-clockwise, so "inside" is left of the edge.
  std::vector<Point2> out = a, in;
  for (size_t i = 0, n = b.size(); i < n && !out.empty(); ++i) {
    const Point2& e0 = b[i];
    const Point2& e1 = b[(i + 1) % n];
    in.swap(out);
    out.clear();
    for (size_t j = 0, m = in.size(); j < m; ++j) {
      const Point2& p = in[j];
      const Point2& q = in[(j + 1) % m];
      const double sp = Cross(e0, e1, p), sq = Cross(e0, e1, q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) {
        const double t = sp / (sp - sq);
        out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
      }
    }
  }
  return out.size() < 3 ? 0.0 : std::fabs(SignedArea(out));
}

double Jaccard(const Corners& a, const Corners& b) {
  const auto pa = ConvexHull({a.begin(), a.end()});
  const auto pb = ConvexHull({b.begin(), b.end()});
  const double area_a = pa.size() < 3 ? 0.0 : SignedArea(pa);
  const double area_b = pb.size() < 3 ? 0.0 : SignedArea(pb);
  const double inter = ConvexIntersectionArea(pa, pb);
  const double uni = area_a + area_b - inter;
  if (!(uni > 0)) return 0.0;
  return std::clamp(inter / uni, 0.0, 1.0);
}

GraspMatch MatchGrasp(const Corners& pred, const std::vector<Corners>& labels,
                      const SuccessRule& rule) {
  GraspMatch m;
  const GraspRect p = FromCorners(pred);  // its theta is AngleDeg's angle, in radians
  for (const auto& label : labels) {
    const GraspRect l = FromCorners(label);
    const double d = std::hypot(l.x - p.x, l.y - p.y);
    const double a = AngleDiffDeg(p.theta * 180.0 / kPi, l.theta * 180.0 / kPi);
    if (m.centre_px < 0 || d < m.centre_px) m.centre_px = d;
    if (m.angle_deg < 0 || a < m.angle_deg) m.angle_deg = a;
    if (a >= rule.max_angle_deg) continue;
    m.best_jaccard = std::max(m.best_jaccard, Jaccard(pred, label));
  }
  m.success = m.best_jaccard > rule.min_jaccard;
  return m;
}

Corners ToWindow(const Corners& c, double ox, double oy, double scale) {
  Corners out;
  for (int i = 0; i < 4; ++i) out[i] = {(c[i].x - ox) * scale, (c[i].y - oy) * scale};
  return out;
}

}  // namespace graspvs
