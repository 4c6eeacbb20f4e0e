#include "graspvs/geometry/pose.h"

#include <cmath>
#include <sstream>

#include "graspvs/common/error.h"

namespace graspvs {

namespace {
constexpr double kPi = 3.14159265358979323846;
double Rad(double d) { return d * kPi / 180; }
double Deg(double r) { return r * 180 / kPi; }

Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}
}  // namespace

Eigen::Isometry3d PoseToMatrix(const Pose6& p) {
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = (Eigen::AngleAxisd(Rad(p[5]), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(Rad(p[4]), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(Rad(p[3]), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  H.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return H;
}

Pose6 MatrixToPose(const Eigen::Isometry3d& H) {
  const Eigen::Matrix3d R = H.linear();
  // R = Rz(g) Ry(b) Rx(a): R(2,0) = -sin b, R(2,1) = cos b sin a, R(2,2) = cos b cos a,
  // R(1,0) = sin g cos b, R(0,0) = cos g cos b.
  // atan2, not asin: asin is ill-conditioned near +-90 deg (1e-16 in R -> 1e-8 rad in beta).
  const double cb = std::hypot(R(0, 0), R(1, 0));
  const double b = std::atan2(-R(2, 0), cb);
  double a, g;
  if (cb > 1e-10) {
    a = std::atan2(R(2, 1), R(2, 2));
    g = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: only alpha -+ gamma is defined; put it all in gamma
    a = 0;
    g = std::atan2(-R(0, 1), R(1, 1));
  }
  const Eigen::Vector3d t = H.translation();
  return {t.x(), t.y(), t.z(), Deg(a), Deg(b), Deg(g)};
}

std::string PoseRangeError(const Pose6& p) {
  static const char* names[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
  for (int i = 0; i < 6; ++i) {
    const double bound = i < 3 ? kMaxPositionM : kMaxAngleDeg;
    if (!std::isfinite(p[i]) || std::abs(p[i]) > bound) {
      std::ostringstream s;
      s << names[i] << " = " << p[i] << (i < 3 ? " m" : " deg") << " is outside +-" << bound << (i < 3 ? " m" : " deg");
      return s.str();
    }
  }
  return "";
}

Pose6 ParsePose(const std::string& text, const std::string& what) {
  std::string s = text;
  for (char& c : s)
    if (c == ',' || c == '[' || c == ']' || c == '(' || c == ')') c = ' ';
  std::istringstream in(s);
  Pose6 p;
  for (double& v : p)
    if (!(in >> v) || !std::isfinite(v))
      throw OptionError(what + ": expected 6 numbers 'x y z alpha beta gamma', got '" + text + "'");
  std::string extra;
  if (in >> extra)
    throw OptionError(what + ": expected 6 numbers 'x y z alpha beta gamma', got '" + text + "'");
  return p;
}

Eigen::Isometry3d RelativePose(const Eigen::Isometry3d& oHd, const Eigen::Isometry3d& oHc) {
  return oHd.inverse() * oHc;
}

Eigen::Vector3d ThetaU(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  return aa.angle() * aa.axis();
}

Twist VelocityLabel(const Eigen::Isometry3d& dHc, double lambda) {
  Twist v;
  v.head<3>() = -lambda * dHc.linear().transpose() * dHc.translation();
  v.tail<3>() = -lambda * ThetaU(dHc.linear());
  return v;
}

Eigen::Isometry3d ExpSE3(const Twist& xi) {
  const Eigen::Vector3d v = xi.head<3>(), w = xi.tail<3>();
  const double th = w.norm();
  const Eigen::Matrix3d W = Skew(w);
  // V = I + (1 - cos th)/th^2 W + (th - sin th)/th^3 W^2, by its series when th is small.
  double a, b;
  if (th < 1e-6) {
    a = 0.5 - th * th / 24;
    b = 1.0 / 6 - th * th / 120;
  } else {
    a = (1 - std::cos(th)) / (th * th);
    b = (th - std::sin(th)) / (th * th * th);
  }
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = th < 1e-12 ? Eigen::Matrix3d::Identity() + W
                          : Eigen::AngleAxisd(th, w / th).toRotationMatrix();
  H.translation() = (Eigen::Matrix3d::Identity() + a * W + b * W * W) * v;
  return H;
}

Pose6 OrbitAbout(const Pose6& p, const Eigen::Vector3d& pivot, double ax_deg, double ay_deg) {
  const Eigen::Isometry3d oHc = PoseToMatrix(p);
  const double k = M_PI / 180;
  // The turn in the camera's frame, the pivot as its centre: oHc' = T(pivot) Rw T(-pivot) oHc.
  const Eigen::Matrix3d Rc =
      (Eigen::AngleAxisd(ax_deg * k, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(ay_deg * k, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = oHc.linear() * Rc * oHc.linear().transpose();
  turn.translation() = pivot - turn.linear() * pivot;
  return MatrixToPose(turn * oHc);
}

bool ViewedTablePoint(const Pose6& p, Eigen::Vector3d* point) {
  const Eigen::Isometry3d oHc = PoseToMatrix(p);
  const Eigen::Vector3d axis = oHc.linear().col(2), c = oHc.translation();
  if (!(axis.z() < -1e-9) || !(c.z() > 0)) return false;
  *point = c - (c.z() / axis.z()) * axis;
  return true;
}

}  // namespace graspvs
