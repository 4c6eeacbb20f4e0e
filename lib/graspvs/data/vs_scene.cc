#include "graspvs/data/vs_scene.h"

#include "graspvs/data/image_io.h"

#include <Eigen/Dense>
#include <algorithm>
#include <filesystem>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "graspvs/data/cornell.h"
#include "graspvs/data/procedural.h"

namespace fs = std::filesystem;

namespace graspvs {

std::string TableOptions::Validate() const {
  if (!(width_m > 0 && width_m < 100)) return "scenes.width_m must be in (0, 100) m";
  if (background < 0 || background > 255) return "scenes.background must be in [0, 255]";
  if (!(relief_m >= 0 && relief_m <= 0.3)) return "scenes.relief_m must be in [0, 0.3] m";
  return "";
}

std::string PhotometricOptions::Validate() const {
  if (!(brightness_sd >= 0 && brightness_sd <= 0.5)) return "photometric.brightness_sd must be in [0, 0.5]";
  if (!(offset_sd >= 0 && offset_sd <= 64)) return "photometric.offset_sd must be in [0, 64]";
  if (!(shadow_probability >= 0 && shadow_probability <= 1))
    return "photometric.shadow_probability must be in [0, 1]";
  if (!(shadow_darkness >= 0 && shadow_darkness < 1)) return "photometric.shadow_darkness must be in [0, 1)";
  if (!(noise_sd >= 0 && noise_sd <= 64)) return "photometric.noise_sd must be in [0, 64]";
  if (!(specular >= 0 && specular <= 255)) return "photometric.specular must be in [0, 255]";
  return "";
}

PhotometricOptions PhotometricOptions::WithoutVariation() const {
  PhotometricOptions p = *this;
  p.brightness_sd = p.offset_sd = p.shadow_probability = p.noise_sd = 0;
  return p;
}

SceneKind SceneKindFromString(const std::string& s) {
  if (s == "single") return SceneKind::kSingle;
  if (s == "multiple") return SceneKind::kMultiple;
  if (s == "book") return SceneKind::kBook;
  if (s == "glossy") return SceneKind::kGlossy;
  if (s == "leaves") return SceneKind::kLeaves;
  throw OptionError("scene kind '" + s + "' must be " + kSceneKinds);
}

std::string ToString(SceneKind k) {
  switch (k) {
    case SceneKind::kSingle: return "single";
    case SceneKind::kMultiple: return "multiple";
    case SceneKind::kBook: return "book";
    case SceneKind::kGlossy: return "glossy";
    case SceneKind::kLeaves: return "leaves";
  }
  return "?";
}

cv::Rect2d ObjectBox(const std::string& texture_path, SceneKind kind, const cv::Size& size) {
  const cv::Rect2d centre_half(size.width / 4.0, size.height / 4.0, size.width / 2.0, size.height / 2.0);
  if (kind != SceneKind::kSingle) return centre_half;
  // Cornell naming: pcdXXXXr.png beside pcdXXXXcpos.txt.
  const std::string suffix = "r.png";
  if (texture_path.size() <= suffix.size() ||
      texture_path.compare(texture_path.size() - suffix.size(), suffix.size(), suffix) != 0)
    return centre_half;
  const std::string cpos = texture_path.substr(0, texture_path.size() - suffix.size()) + "cpos.txt";
  if (!fs::exists(cpos)) return centre_half;
  const RectangleFile rf = ReadRectangles(cpos);
  if (rf.rects.empty()) return centre_half;
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const Corners& r : rf.rects)
    for (const auto& p : r) {
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    }
  return cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
}

Eigen::Vector3d PlanarScene::TableAt(double u, double v) const {
  const double m = metres_per_px();
  const Eigen::Vector2d p = centre + (u - (texture.cols - 1) / 2.0) * m * u_axis +
                            (v - (texture.rows - 1) / 2.0) * m * v_axis;
  return {p.x(), p.y(), 0.0};
}

Eigen::Vector3d PlanarScene::ObjectAt(double u, double v) const { return TableAt(u, v) + Eigen::Vector3d(0, 0, relief_m); }

double ReliefSideShade(int side) {
  static constexpr double kShade[4] = {0.78, 0.62, 0.5, 0.7};
  return kShade[side & 3];
}

PlanarScene MakePlanarScene(const std::string& texture_path, SceneKind kind, double width_m,
                            const Pose6& reference, int background) {
  // leaves:<seed> is drawn (data/procedural.h) at twice a Cornell photo's size.
  const cv::Mat texture = kind == SceneKind::kLeaves ? DeadLeavesTexture(LeavesSeed(texture_path), {1280, 960})
                                                     : ReadImage(texture_path);
  PlanarScene s = PlaceTexture(texture, ObjectBox(texture_path, kind, texture.size()), kind, width_m, reference,
                               background);
  s.texture_path = texture_path;
  return s;
}

PlanarScene PlaceTexture(const cv::Mat& texture, const cv::Rect2d& object_box, SceneKind kind, double width_m,
                         const Pose6& reference, int background, double turn_deg) {
  PlanarScene s;
  s.kind = kind;
  s.texture = texture;
  if (!(width_m > 0)) throw OptionError("scenes.width_m must be > 0");
  s.width_m = width_m;
  s.background = background;
  const Eigen::Isometry3d H = PoseToMatrix(reference);
  const Eigen::Vector3d axis = H.linear().col(2), C = H.translation();
  if (!(axis.z() < -1e-3) || !(C.z() > 0))
    throw OptionError("poses.reference must look down at the table (z > 0, optical axis towards z < 0)");
  const Eigen::Vector3d hit = C + (-C.z() / axis.z()) * axis;
  s.centre = hit.head<2>();
  const Eigen::Vector2d x = H.linear().col(0).head<2>(), y = H.linear().col(1).head<2>();
  s.u_axis = x.norm() > 1e-6 ? x.normalized() : Eigen::Vector2d(1, 0);
  s.v_axis = Eigen::Vector2d(-s.u_axis.y(), s.u_axis.x());
  if (s.v_axis.dot(y) < 0) s.v_axis = -s.v_axis;
  if (turn_deg != 0) {
    const Eigen::Rotation2Dd turn(turn_deg * M_PI / 180);
    s.u_axis = turn * s.u_axis;
    s.v_axis = turn * s.v_axis;
  }
  s.object_box = object_box;
  return s;
}

bool SceneVariation::Varies() const {
  return height_max > 0 || width_max > 0 || turn_deg != 0 || tilt_sd_deg != 0 || crop < 1 || mirror > 0 ||
         colour_sd > 0 || extra_object > 0 || shift_m > 0 || relief_max > 0;
}

std::string SceneVariation::Validate() const {
  if (copies < 1 || copies > 10000) return "scenes.copies must be in [1, 10000]";
  if (!(height_min >= 0 && height_max >= height_min && height_max < 100))
    return "scenes.vary_height_max must be >= scenes.vary_height_min >= 0 and < 100 m (both 0: poses.reference's)";
  if (height_max > 0 && !(height_min > 0)) return "scenes.vary_height_min must be > 0 m";
  if (!(width_min >= 0 && width_max >= width_min && width_max < 100))
    return "scenes.vary_width_max must be >= scenes.vary_width_min >= 0 and < 100 m (both 0: scenes.width_m)";
  if (width_max > 0 && !(width_min > 0)) return "scenes.vary_width_min must be > 0 m";
  if (!(turn_deg >= 0 && turn_deg <= 180)) return "scenes.vary_turn_deg must be in [0, 180]";
  if (!(tilt_sd_deg >= 0 && tilt_sd_deg <= 30)) return "scenes.vary_tilt_deg must be in [0, 30]";
  if (!(crop > 0 && crop <= 1)) return "scenes.vary_crop must be in (0, 1]";
  if (!(mirror >= 0 && mirror <= 1)) return "scenes.vary_mirror must be in [0, 1]";
  if (!(colour_sd >= 0 && colour_sd <= 0.5)) return "scenes.vary_colour_sd must be in [0, 0.5]";
  if (!(extra_object >= 0 && extra_object <= 1)) return "scenes.vary_extra_object must be in [0, 1]";
  if (!(shift_m >= 0 && shift_m <= 10)) return "scenes.vary_shift must be in [0, 10] m";
  if (!(reference_visible > 0 && reference_visible <= 1)) return "scenes.vary_reference_visible must be in (0, 1]";
  if (!(relief_min >= 0 && relief_max >= relief_min && relief_max <= 0.3))
    return "scenes.vary_relief_max must be >= scenes.vary_relief_min >= 0 and <= 0.3 m (both 0: scenes.relief_m)";
  return "";
}

namespace {

double UniformIn(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.Uniform01(); }

// Pastes `from`'s object box (with a margin) into `to` where it does not cover `keep`; false
// when there is no room.
bool PasteObject(const PlanarScene& from, const cv::Rect2d& keep, cv::Mat& to, Rng& rng) {
  const cv::Rect whole(0, 0, from.texture.cols, from.texture.rows);
  const cv::Rect2d& b = from.object_box;
  const cv::Rect src = cv::Rect(cv::Point(b.x - 0.1 * b.width, b.y - 0.1 * b.height),
                                cv::Point(b.x + 1.1 * b.width, b.y + 1.1 * b.height)) & whole;
  if (src.width < 4 || src.height < 4 || src.width >= to.cols || src.height >= to.rows) return false;
  const cv::Rect2d keep_margin(keep.x - 8, keep.y - 8, keep.width + 16, keep.height + 16);
  for (int tries = 0; tries < 20; ++tries) {
    const cv::Rect dst(static_cast<int>(rng.Uniform(to.cols - src.width + 1)),
                       static_cast<int>(rng.Uniform(to.rows - src.height + 1)), src.width, src.height);
    if ((cv::Rect2d(dst) & keep_margin).area() > 0) continue;
    from.texture(src).copyTo(to(dst));
    return true;
  }
  return false;
}

}  // namespace

VariedScene VaryScene(const PlanarScene& base, const Pose6& reference, double width_m, const SceneVariation& v,
                      const std::vector<const PlanarScene*>& others, Rng& rng) {
  cv::Mat texture = base.texture.clone();
  cv::Rect2d box = base.object_box;
  if (v.crop < 1) {  // a window of the photo that still holds the object box
    const int W = texture.cols, H = texture.rows;
    const int w = std::min(W, std::max(static_cast<int>(std::ceil(box.width)) + 2, static_cast<int>(W * UniformIn(rng, v.crop, 1))));
    const int h = std::min(H, std::max(static_cast<int>(std::ceil(box.height)) + 2, static_cast<int>(H * UniformIn(rng, v.crop, 1))));
    const int x_lo = std::clamp(static_cast<int>(std::ceil(box.x + box.width)) - w, 0, W - w);
    const int x_hi = std::clamp(static_cast<int>(std::floor(box.x)), x_lo, W - w);
    const int y_lo = std::clamp(static_cast<int>(std::ceil(box.y + box.height)) - h, 0, H - h);
    const int y_hi = std::clamp(static_cast<int>(std::floor(box.y)), y_lo, H - h);
    const int x0 = x_lo + static_cast<int>(rng.Uniform(x_hi - x_lo + 1));
    const int y0 = y_lo + static_cast<int>(rng.Uniform(y_hi - y_lo + 1));
    texture = texture(cv::Rect(x0, y0, w, h)).clone();
    box.x -= x0;
    box.y -= y0;
  }
  if (v.extra_object > 0 && !others.empty() && rng.Uniform01() < v.extra_object)
    PasteObject(*others[rng.Uniform(others.size())], box, texture, rng);
  if (v.mirror > 0 && rng.Uniform01() < v.mirror) {
    cv::flip(texture, texture, 1);
    box.x = texture.cols - box.x - box.width;
  }
  if (v.colour_sd > 0) {
    cv::Scalar gain;
    for (int c = 0; c < 3; ++c) gain[c] = std::clamp(1 + v.colour_sd * rng.Normal(), 0.7, 1.3);
    cv::multiply(texture, gain, texture);  // saturates at 255
  }
  VariedScene out;
  out.reference = reference;
  if (v.height_max > 0) out.reference[2] = UniformIn(rng, v.height_min, v.height_max);
  if (v.tilt_sd_deg > 0) {
    out.reference[3] += v.tilt_sd_deg * rng.Normal();
    out.reference[4] += v.tilt_sd_deg * rng.Normal();
  }
  double width = v.width_max > 0 ? UniformIn(rng, v.width_min, v.width_max) : width_m;
  const double turn = v.turn_deg > 0 ? UniformIn(rng, -v.turn_deg, v.turn_deg) : 0;
  out.turn_deg = turn;
  if (v.shift_m > 0) {
    // The photo is centred under the reference camera; moving it by (du, dv) px is the same as
    // padding 2|du| (2|dv|) px of bare table on the side it moves away from, at the same scale.
    const double px_per_m = texture.cols / width;
    const int du = static_cast<int>(std::lround(UniformIn(rng, -v.shift_m, v.shift_m) * px_per_m));
    const int dv = static_cast<int>(std::lround(UniformIn(rng, -v.shift_m, v.shift_m) * px_per_m));
    const int left = du > 0 ? 2 * du : 0, right = du < 0 ? -2 * du : 0;
    const int top = dv > 0 ? 2 * dv : 0, bottom = dv < 0 ? -2 * dv : 0;
    width *= static_cast<double>(texture.cols + left + right) / texture.cols;
    cv::copyMakeBorder(texture, texture, top, bottom, left, right, cv::BORDER_CONSTANT,
                       cv::Scalar::all(base.background));
    box.x += left;
    box.y += top;
  }
  out.scene = PlaceTexture(texture, box, base.kind, width, out.reference, base.background, turn);
  out.scene.texture_path = base.texture_path;
  // Drawn last: the datasets made before relief keep their scenes.
  out.scene.relief_m = v.relief_max > 0 ? UniformIn(rng, v.relief_min, v.relief_max) : base.relief_m;
  return out;
}

Eigen::Matrix3d PlaneToImage(const CameraIntrinsics& k, const Pose6& pose, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Isometry3d H = PoseToMatrix(pose);
  Eigen::Matrix3d M;  // source (s, t, 1) -> base point origin + s a + t b, less the camera centre
  M.col(0) = a;
  M.col(1) = b;
  M.col(2) = origin - H.translation();
  return k.K() * H.linear().transpose() * M;
}

namespace {

// The texture's plane raised by `z` (0: the table, relief_m: the box's top) -> image.
Eigen::Matrix3d TexturePlaneToImage(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose, double z) {
  const double m = s.metres_per_px();
  const Eigen::Vector3d a(m * s.u_axis.x(), m * s.u_axis.y(), 0), b(m * s.v_axis.x(), m * s.v_axis.y(), 0);
  return PlaneToImage(k, pose, s.TableAt(0, 0) + Eigen::Vector3d(0, 0, z), a, b);
}

}  // namespace

Eigen::Matrix3d TextureToImage(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose) {
  return TexturePlaneToImage(s, k, pose, 0);
}

double VisibleObjectFraction(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose) {
  const cv::Rect2d& b = s.object_box;
  auto in_view = [&](double u, double v) {
    Eigen::Vector2d px;
    return Project(k, pose, s.ObjectAt(u, v), &px) && px.x() >= 0 && px.y() >= 0 &&
           px.x() <= k.width - 1 && px.y() <= k.height - 1;
  };
  if (!in_view(b.x + b.width / 2, b.y + b.height / 2)) return 0;
  int seen = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) seen += in_view(b.x + b.width * i / 4, b.y + b.height * j / 4);
  return seen / 25.0;
}

namespace {

cv::Mat ToCv(const Eigen::Matrix3d& H) {
  cv::Mat h(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) h.at<double>(r, c) = H(r, c);
  return h;
}

// Draws the planar face `src` (source pixel (s, t) -> image by H) over `img` inside the image
// polygon `corners`, warping only the polygon's bounding box. A face with a corner behind the
// camera is not drawn (a camera looking down never has one).
void DrawFace(const cv::Mat& src, const Eigen::Matrix3d& H, const std::array<Eigen::Vector3d, 4>& corners,
              const CameraIntrinsics& k, const Pose6& pose, cv::Mat& img) {
  constexpr int kShift = 4;  // fillConvexPoly's fractional bits: the polygon to 1/16 px
  std::vector<cv::Point> poly;
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const Eigen::Vector3d& c : corners) {
    Eigen::Vector2d px;
    if (!Project(k, pose, c, &px)) return;
    px = px.cwiseMax(-1e6).cwiseMin(1e6);  // a corner near the camera plane: keep the fixed point in int
    x0 = std::min(x0, px.x()), y0 = std::min(y0, px.y()), x1 = std::max(x1, px.x()), y1 = std::max(y1, px.y());
    poly.emplace_back(cvRound(px.x() * (1 << kShift)), cvRound(px.y() * (1 << kShift)));
  }
  const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(std::floor(std::max(x0, -1.0))),
                                          static_cast<int>(std::floor(std::max(y0, -1.0)))),
                                cv::Point(static_cast<int>(std::ceil(std::min(x1, k.width + 1.0))) + 1,
                                          static_cast<int>(std::ceil(std::min(y1, k.height + 1.0))) + 1)) &
                       cv::Rect(0, 0, img.cols, img.rows);
  if (roi.empty()) return;
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -roi.x, shift(1, 2) = -roi.y;
  cv::Mat patch, mask = cv::Mat::zeros(roi.size(), CV_8U);
  cv::warpPerspective(src, patch, ToCv(shift * H), roi.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  for (cv::Point& p : poly) p -= cv::Point(roi.x << kShift, roi.y << kShift);
  cv::fillConvexPoly(mask, poly, cv::Scalar(255), cv::LINE_8, kShift);
  patch.copyTo(img(roi), mask);
}

// The relief box over the table render: its sides facing the camera, then its top.
void DrawRelief(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose, cv::Mat& img) {
  const cv::Rect2d& b = s.object_box;
  const double m = s.metres_per_px(), h = s.relief_m;
  const Eigen::Vector3d up(0, 0, h);
  const Eigen::Vector3d C = PoseToMatrix(pose).translation();
  const double us[4] = {b.x, b.x + b.width, b.x + b.width, b.x}, vs[4] = {b.y, b.y, b.y + b.height, b.y + b.height};
  std::array<Eigen::Vector3d, 4> foot;
  for (int i = 0; i < 4; ++i) foot[i] = s.TableAt(us[i], vs[i]);
  const Eigen::Vector3d centre = 0.25 * (foot[0] + foot[1] + foot[2] + foot[3]);
  const cv::Rect whole(0, 0, s.texture.cols, s.texture.rows);
  // The box's first and last texture column and row.
  const int c0 = cvFloor(b.x), c1 = cvCeil(b.x + b.width) - 1, r0 = cvFloor(b.y), r1 = cvCeil(b.y + b.height) - 1;
  const int rows = std::max(2, static_cast<int>(std::lround(h / m)));  // the side's height in texture pixels
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& p = foot[i];
    const Eigen::Vector3d& q = foot[(i + 1) & 3];
    Eigen::Vector3d out = 0.5 * (p + q) - centre;
    out.z() = 0;
    if ((C - 0.5 * (p + q) - 0.5 * up).dot(out) <= 0) continue;  // faces away from the camera
    // The side's texture: the top's edge along it (a row or a column of the box), drawn down.
    const cv::Rect edge = (i == 0 ? cv::Rect(c0, r0, c1 - c0 + 1, 1)
                           : i == 1 ? cv::Rect(c1, r0, 1, r1 - r0 + 1)
                           : i == 2 ? cv::Rect(c0, r1, c1 - c0 + 1, 1)
                                    : cv::Rect(c0, r0, 1, r1 - r0 + 1)) & whole;
    if (edge.empty()) continue;
    cv::Mat line = s.texture(edge).clone();
    if (i % 2 == 1) line = line.t();
    if (i >= 2) cv::flip(line, line, 1);  // runs from corner i to corner i + 1
    cv::Mat side;
    cv::repeat(line, rows, 1, side);
    side.convertTo(side, -1, ReliefSideShade(i));
    const Eigen::Vector3d a = (q - p) / side.cols, down = -up / rows;
    DrawFace(side, PlaneToImage(k, pose, p + up, a, down), {p + up, q + up, q, p}, k, pose, img);
  }
  if (C.z() <= h) return;  // the top is seen from above only
  DrawFace(s.texture, TexturePlaneToImage(s, k, pose, h), {foot[0] + up, foot[1] + up, foot[2] + up, foot[3] + up}, k,
           pose, img);
}

}  // namespace

cv::Mat RenderGeometry(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose) {
  cv::Mat out;
  // warpPerspective inverts H and samples the texture bilinearly at each image pixel: the exact
  // plane-induced mapping, no forward splatting.
  cv::warpPerspective(s.texture, out, ToCv(TextureToImage(s, k, pose)), cv::Size(k.width, k.height),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(s.background));
  if (s.relief_m > 0) DrawRelief(s, k, pose, out);
  return out;
}

namespace {

// noise_seed null: the noise continues the lighting's random stream (one seed per capture).
cv::Mat Render(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose, const PhotometricOptions& photo,
               uint64_t seed, const uint64_t* noise_seed) {
  cv::Mat img = RenderGeometry(s, k, pose);
  Rng rng(seed);
  // One pass over the pixels (the servo loop renders every frame): every effect is
  // precomputed as a per-pixel factor or a separable term.
  // A cast shadow (the arm's, a person's): a soft-edged band across the view.
  bool shadow = false;
  double nx = 0, ny = 0, px = 0, py = 0;
  std::vector<float> band;  // light factor against the distance to the band's axis, in 1/4 px
  if (rng.Uniform01() < photo.shadow_probability) {
    shadow = true;
    const double angle = rng.Uniform01() * M_PI;
    nx = std::cos(angle), ny = std::sin(angle);
    px = rng.Uniform01() * k.width, py = rng.Uniform01() * k.height;
    const double half_width = 40 + rng.Uniform01() * 100, soft = 8 + rng.Uniform01() * 20;
    const double dark = photo.shadow_darkness * (0.4 + 0.6 * rng.Uniform01());
    band.resize(static_cast<size_t>(4 * (half_width + 8 * soft)) + 1);
    for (size_t i = 0; i < band.size(); ++i)
      band[i] = static_cast<float>(1 - dark / (1 + std::exp((i / 4.0 - half_width) / soft)));
  }
  // Global brightness of the capture.
  const float g0 = static_cast<float>(std::clamp(1.0 + photo.brightness_sd * rng.Normal(), 0.6, 1.4));
  const float offset = static_cast<float>(photo.offset_sd * rng.Normal());
  // Glossy print: the mirror image of a fixed lamp moves with the camera. The lamp hangs 1.5 m
  // above the table, offset from the scene centre; the highlight is where the camera sees its
  // reflection (the point of the table on the line from the mirrored camera to the lamp).
  std::vector<float> spec_x, spec_y;  // separable Gaussian: specular * gx[x] * gy[y]
  if (s.kind == SceneKind::kGlossy && photo.specular > 0) {
    const Eigen::Vector3d lamp(s.centre.x() + 0.12, s.centre.y() - 0.08, 1.5);
    const Eigen::Vector3d C = PoseToMatrix(pose).translation();
    const double t = C.z() / (C.z() + lamp.z());
    const Eigen::Vector3d spot(C.x() + t * (lamp.x() - C.x()), C.y() + t * (lamp.y() - C.y()), 0);
    Eigen::Vector2d at;
    if (Project(k, pose, spot, &at)) {
      const double sigma = 0.07 * k.width;
      spec_x.resize(k.width);
      spec_y.resize(k.height);
      for (int x = 0; x < k.width; ++x)
        spec_x[x] = static_cast<float>(photo.specular * std::exp(-(x - at.x()) * (x - at.x()) / (2 * sigma * sigma)));
      for (int y = 0; y < k.height; ++y)
        spec_y[y] = static_cast<float>(std::exp(-(y - at.y()) * (y - at.y()) / (2 * sigma * sigma)));
    }
  }
  // Sensor noise: N(0, sd) drawn from a seeded table of normals by a per-pixel xorshift.
  Rng own_noise(noise_seed ? *noise_seed : 0);
  Rng& noise = noise_seed ? own_noise : rng;
  constexpr int kTable = 4096;
  std::vector<float> normals;
  if (photo.noise_sd > 0) {
    normals.resize(kTable);
    for (float& n : normals) n = static_cast<float>(photo.noise_sd * noise.Normal());
  }
  uint64_t state = noise.Next() | 1;
  const bool identity = !shadow && g0 == 1.f && offset == 0.f && spec_x.empty() && normals.empty();
  if (identity) return img;
  for (int y = 0; y < k.height; ++y) {
    uint8_t* row = img.ptr<uint8_t>(y);
    const float sy = spec_y.empty() ? 0.f : spec_y[y];
    for (int x = 0; x < k.width; ++x, row += 3) {
      float g = g0;
      if (shadow) {
        const auto q = static_cast<size_t>(4 * std::abs((x - px) * nx + (y - py) * ny));
        if (q < band.size()) g *= band[q];
      }
      const float add = offset + (spec_x.empty() ? 0.f : spec_x[x] * sy);
      for (int c = 0; c < 3; ++c) {
        float v = row[c] * g + add;
        if (!normals.empty()) {
          state ^= state << 13, state ^= state >> 7, state ^= state << 17;
          v += normals[state & (kTable - 1)];
        }
        row[c] = cv::saturate_cast<uint8_t>(v);
      }
    }
  }
  return img;
}

}  // namespace

cv::Mat RenderView(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose,
                   const PhotometricOptions& photo, uint64_t seed) {
  return Render(s, k, pose, photo, seed, nullptr);
}

cv::Mat RenderView(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose,
                   const PhotometricOptions& photo, uint64_t lighting_seed, uint64_t noise_seed) {
  return Render(s, k, pose, photo, lighting_seed, &noise_seed);
}

}  // namespace graspvs
