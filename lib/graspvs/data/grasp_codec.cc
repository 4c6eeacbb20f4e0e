#include "graspvs/data/grasp_codec.h"

#include <cmath>

#include "graspvs/common/error.h"

namespace graspvs {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

GraspAngle GraspAngleFromString(const std::string& s) {
  if (s == "theta") return GraspAngle::kTheta;
  if (s == "sincos") return GraspAngle::kSinCos;
  throw OptionError("angle encoding must be theta or sincos, got '" + s + "'");
}

double WrapHalfTurn(double theta) {
  double t = std::fmod(theta + kPi / 2, kPi);
  if (t < 0) t += kPi;
  return t - kPi / 2;
}

std::array<float, kMaxGraspOutputs> GraspTargetCodec::Encode(const GraspRect& r) const {
  const double h = size / 2;
  std::array<float, kMaxGraspOutputs> t{static_cast<float>((r.x - h) / h), static_cast<float>((r.y - h) / h),
                                        static_cast<float>(r.w / h), static_cast<float>(r.h / h), 0.f, 0.f};
  if (angle == GraspAngle::kTheta) {
    t[4] = static_cast<float>(WrapHalfTurn(r.theta) / (kPi / 2));
  } else {
    t[4] = static_cast<float>(std::cos(2 * r.theta));
    t[5] = static_cast<float>(std::sin(2 * r.theta));
  }
  return t;
}

int GraspTargetCodec::Best(const float* outputs) const {
  if (hypotheses == 1) return 0;
  const float* score = outputs + hypotheses * Dims();
  int best = 0;
  for (int k = 1; k < hypotheses; ++k)
    if (score[k] > score[best]) best = k;
  return best;
}

GraspRect GraspTargetCodec::Decode(const float* v) const {
  const double h = size / 2;
  const double theta = angle == GraspAngle::kTheta ? v[4] * (kPi / 2) : 0.5 * std::atan2(v[5], v[4]);
  return {v[0] * h + h, v[1] * h + h, std::fabs(v[2]) * h, std::fabs(v[3]) * h, theta};
}

}  // namespace graspvs
