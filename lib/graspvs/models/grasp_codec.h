// How a grasp rectangle in crop pixels becomes the network's 5 regression targets and back.
// No LibTorch: the data loader, the evaluator and predict share it.
//
//   x' = (x - S/2) / (S/2)   y' = (y - S/2) / (S/2)     centre, in [-1, 1] inside the crop
//   w' = w / (S/2)           h' = h / (S/2)             sizes, about 0.1 .. 0.8 on Cornell
//   theta' = wrap(theta) / (pi/2)                       wrap to [-pi/2, pi/2): in [-1, 1)
//
// theta's 180-degree symmetry: a grasp and its half-turn are the same grasp, so labels are
// wrapped into [-90, 90) degrees before encoding, and a decoded angle is read modulo 180 by the
// metric. The cut at +-90 degrees stays (a near-vertical grasp may be labelled +89 or -89); the
// paper's five outputs keep it, and the MSE pays for it on near-vertical labels only.
#pragma once

#include <array>

#include "graspvs/geometry/rectangle.h"

namespace graspvs {

struct GraspTargetCodec {
  double size = 224;  // side of the network input, px

  std::array<float, 5> Encode(const GraspRect& r) const;
  GraspRect Decode(const float* v) const;
};

// theta wrapped into [-pi/2, pi/2).
double WrapHalfTurn(double theta);

}  // namespace graspvs
