// How a grasp rectangle in crop pixels becomes the network's regression targets and back.
// No LibTorch: the data loader, the evaluator and predict share it.
//
//   x' = (x - S/2) / (S/2)   y' = (y - S/2) / (S/2)     centre, in [-1, 1] inside the crop
//   w' = w / (S/2)           h' = h / (S/2)             sizes, about 0.1 .. 0.8 on Cornell
//   theta:  theta' = wrap(theta) / (pi/2)               the paper's 5 outputs, wrap to [-pi/2, pi/2)
//   sincos: cos 2 theta, sin 2 theta                    6 outputs, no cut
//
// theta's 180-degree symmetry: a grasp and its half-turn are the same grasp. The paper's
// encoding wraps labels into [-90, 90) degrees and keeps a cut at +-90 (a near-vertical grasp
// may be labelled +89 or -89, and the MSE pays for it). (cos 2 theta, sin 2 theta) is continuous
// over the whole half-turn; the decoded angle is atan2(s, c) / 2.
#pragma once

#include <array>
#include <string>

#include "graspvs/geometry/rectangle.h"
#include "graspvs/models/options.h"

namespace graspvs {

enum class GraspAngle { kTheta, kSinCos };
GraspAngle GraspAngleFromString(const std::string& s);  // "theta" | "sincos"; throws OptionError

inline constexpr int kMaxGraspOutputs = 6;

// With hypotheses K > 1 (model.hypotheses) the network's Outputs() are K rectangles of Dims()
// each, then K scores: [r_0 .. r_{K-1}, s_0 .. s_{K-1}]; the answer is the top-scored rectangle.
struct GraspTargetCodec {
  double size = 224;  // side of the network input, px
  GraspAngle angle = GraspAngle::kTheta;
  int hypotheses = 1;

  int Dims() const { return GraspRectDims(angle == GraspAngle::kSinCos); }  // one rectangle (a target)
  int Outputs() const { return GraspOutputs(Dims(), hypotheses); }
  // The first Dims() entries are the target.
  std::array<float, kMaxGraspOutputs> Encode(const GraspRect& r) const;
  // One rectangle's Dims() values -> the rectangle in input pixels.
  GraspRect Decode(const float* v) const;
  // The index of the top-scored rectangle of one input's Outputs() values (0 when K is 1; the
  // first on a tie), and that rectangle.
  int Best(const float* outputs) const;
  GraspRect DecodeBest(const float* outputs) const { return Decode(outputs + Best(outputs) * Dims()); }
};

// G when hypotheses = G x G with G > 1, else 0 (train.hypothesis_assign cell's grid).
inline int HypothesesGrid(int hypotheses) {
  for (int g = 2; g * g <= hypotheses; ++g)
    if (g * g == hypotheses) return g;
  return 0;
}

// theta wrapped into [-pi/2, pi/2).
double WrapHalfTurn(double theta);

}  // namespace graspvs
