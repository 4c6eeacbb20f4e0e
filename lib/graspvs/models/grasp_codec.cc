#include "graspvs/models/grasp_codec.h"

#include <cmath>

namespace graspvs {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double WrapHalfTurn(double theta) {
  double t = std::fmod(theta + kPi / 2, kPi);
  if (t < 0) t += kPi;
  return t - kPi / 2;
}

std::array<float, 5> GraspTargetCodec::Encode(const GraspRect& r) const {
  const double h = size / 2;
  return {static_cast<float>((r.x - h) / h), static_cast<float>((r.y - h) / h),
          static_cast<float>(r.w / h), static_cast<float>(r.h / h),
          static_cast<float>(WrapHalfTurn(r.theta) / (kPi / 2))};
}

GraspRect GraspTargetCodec::Decode(const float* v) const {
  const double h = size / 2;
  return {v[0] * h + h, v[1] * h + h, std::fabs(v[2]) * h, std::fabs(v[3]) * h,
          v[4] * (kPi / 2)};
}

}  // namespace graspvs
