// An independent reference for the rectangle geometry: Boost.Geometry's polygon intersection.
#pragma once

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <vector>

#include "graspvs/geometry/rectangle.h"

namespace graspvs::test {

inline double BoostJaccard(const Corners& a, const Corners& b) {
  namespace bg = boost::geometry;
  using P = bg::model::d2::point_xy<double>;
  using Poly = bg::model::polygon<P>;
  auto make = [](const Corners& c) {
    Poly p;
    for (const auto& q : c) bg::append(p.outer(), P(q.x, q.y));
    bg::append(p.outer(), P(c[0].x, c[0].y));
    bg::correct(p);
    return p;
  };
  const Poly pa = make(a), pb = make(b);
  std::vector<Poly> inter;
  bg::intersection(pa, pb, inter);
  double ai = 0;
  for (const auto& p : inter) ai += bg::area(p);
  const double u = bg::area(pa) + bg::area(pb) - ai;
  return u > 0 ? ai / u : 0;
}

}  // namespace graspvs::test
