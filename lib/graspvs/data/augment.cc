#include "graspvs/data/augment.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"

namespace graspvs {

std::string AugmentOptions::Validate() const {
  if (!(rotation_deg >= 0 && rotation_deg <= 180)) return "augment.rotation_deg must be in [0, 180]";
  if (!(shift_px >= 0 && shift_px <= 1000)) return "augment.shift_px must be in [0, 1000] source pixels";
  if (!(scale_min > 0 && scale_min <= scale_max && scale_max <= 4))
    return "augment.scale_min must be > 0 and <= augment.scale_max <= 4";
  if (!(brightness >= 0 && brightness < 1)) return "augment.brightness must be in [0, 1)";
  if (!(contrast >= 0 && contrast < 1)) return "augment.contrast must be in [0, 1)";
  if (!(saturation >= 0 && saturation <= 1)) return "augment.saturation must be in [0, 1]";
  if (!(invert >= 0 && invert <= 1)) return "augment.invert must be in [0, 1]";
  return "";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

double UniformIn(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.Uniform01(); }

}  // namespace

PhotometricDraw DrawPhotometric(const AugmentOptions& a, Rng& rng) {
  PhotometricDraw d;
  d.offset = UniformIn(rng, -a.brightness, a.brightness) * 255;
  d.gain = UniformIn(rng, 1 - a.contrast, 1 + a.contrast);
  d.colour = UniformIn(rng, 1 - a.saturation, 1 + a.saturation);
  if (a.channel_shuffle) {
    std::vector<int> c = {0, 1, 2};
    rng.Shuffle(c);
    d.channels = {c[0], c[1], c[2]};
  }
  if (a.invert > 0) d.invert = rng.Uniform01() < a.invert;
  return d;
}

double GreyMean(const cv::Mat& bgr) {
  cv::Mat f, grey;
  bgr.convertTo(f, CV_32FC3);
  cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
  return cv::mean(grey)[0];
}

void ApplyPhotometric(const PhotometricDraw& d, double mean, cv::Mat* bgr) {
  cv::Mat f;
  bgr->convertTo(f, CV_32FC3);
  cv::Mat grey;
  cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  f = grey + (f - grey) * d.colour;                                         // saturation about the grey
  f = (f - cv::Scalar::all(mean)) * d.gain + cv::Scalar::all(mean + d.offset);  // contrast, brightness
  if (d.channels != std::array<int, 3>{0, 1, 2}) {
    cv::Mat shuffled(f.size(), f.type());
    const int from_to[] = {d.channels[0], 0, d.channels[1], 1, d.channels[2], 2};
    cv::mixChannels(&f, 1, &shuffled, 1, from_to, 3);
    f = shuffled;
  }
  if (d.invert) f = cv::Scalar::all(255) - f;
  f.convertTo(*bgr, CV_8UC3);  // saturates to [0, 255]
}

cv::Mat AugmentedCrop(const cv::Mat& image, const CornellImage& im, const CropInstance& in,
                      const CropOptions& crop, const AugmentOptions& a, uint64_t draw_seed,
                      std::vector<Corners>* labels) {
  if (!a.Enabled()) {
    *labels = CropLabels(im, in, crop);
    return MakeCrop(image, in, crop);
  }
  Rng rng(draw_seed);
  cv::Mat out;
  if (!a.Geometric()) {
    *labels = CropLabels(im, in, crop);
    out = MakeCrop(image, in, crop);
  } else {
    const double S = crop.out_size, W = crop.window;
    const double angle = UniformIn(rng, -a.rotation_deg, a.rotation_deg) * kPi / 180;
    const double scale = UniformIn(rng, a.scale_min, a.scale_max);
    const bool flip = a.flip && rng.Uniform(2) == 1;
    // Drawn only when enabled, so a config without it sees the same stream as before it existed.
    const double sx = a.shift_px > 0 ? UniformIn(rng, -a.shift_px, a.shift_px) : 0;
    const double sy = a.shift_px > 0 ? UniformIn(rng, -a.shift_px, a.shift_px) : 0;
    // p_input = S/2 + k R F (p - c): the (shifted) window's centre lands at the input's centre.
    const double cx = in.ox + W / 2 + sx, cy = in.oy + W / 2 + sy;
    double k = scale * S / W;
    const double f = flip ? -1 : 1, ca = std::cos(angle), sa = std::sin(angle);
    auto map = [&](const Point2& p, double k_) {
      const double x = f * (p.x - cx), y = p.y - cy;
      return Point2{S / 2 + k_ * (ca * x - sa * y), S / 2 + k_ * (sa * x + ca * y)};
    };
    // The positives' box after the map; shrink until it fits with a 2 px margin, then shift it in.
    const double margin = 2;
    double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
    for (const auto& c : im.positives)
      for (const auto& p : c) {
        const Point2 q = map(p, 1.0);
        lo_x = std::min(lo_x, q.x - S / 2), hi_x = std::max(hi_x, q.x - S / 2);
        lo_y = std::min(lo_y, q.y - S / 2), hi_y = std::max(hi_y, q.y - S / 2);
      }
    const double extent = std::max(hi_x - lo_x, hi_y - lo_y);
    if (extent > 0) k = std::min(k, (S - 2 * margin) / extent);
    auto shift = [&](double lo, double hi) {  // box [S/2 + k lo, S/2 + k hi] into [margin, S - margin]
      const double a0 = S / 2 + k * lo, a1 = S / 2 + k * hi;
      if (a0 < margin) return margin - a0;
      if (a1 > S - margin) return S - margin - a1;
      return 0.0;
    };
    const double dx = shift(lo_x, hi_x), dy = shift(lo_y, hi_y);
    // The same map as a 2x3 matrix for warpAffine.
    cv::Matx23d M(k * ca * f, -k * sa, 0, k * sa * f, k * ca, 0);
    M(0, 2) = S / 2 + dx - (M(0, 0) * cx + M(0, 1) * cy);
    M(1, 2) = S / 2 + dy - (M(1, 0) * cx + M(1, 1) * cy);
    // warpAffine has no INTER_AREA; at MakeCrop's 0.7x the bilinear crop differs little.
    cv::warpAffine(image, out, M, cv::Size(crop.out_size, crop.out_size), cv::INTER_LINEAR,
                   cv::BORDER_REFLECT_101);
    labels->clear();
    for (const auto& c : im.positives) {
      Corners m;
      for (int i = 0; i < 4; ++i)
        m[i] = {M(0, 0) * c[i].x + M(0, 1) * c[i].y + M(0, 2), M(1, 0) * c[i].x + M(1, 1) * c[i].y + M(1, 2)};
      labels->push_back(m);
    }
  }
  if (a.Photometric()) ApplyPhotometric(DrawPhotometric(a, rng), GreyMean(out), &out);
  return out;
}

std::string TestTimeAugment::Validate() const {
  if (rotations < 1 || rotations > 64) return "predict.rotations must be in [1, 64]";
  return "";
}

std::vector<cv::Mat> TestTimeViews(const cv::Mat& input, const TestTimeAugment& t,
                                   std::vector<std::array<double, 6>>* maps) {
  const double c = (input.cols - 1) / 2.0;  // the centre, in warpAffine's pixel coordinates
  std::vector<cv::Mat> views;
  maps->clear();
  for (int m = 0; m < (t.mirror ? 2 : 1); ++m) {
    for (int r = 0; r < t.rotations; ++r) {
      const double a = 2 * M_PI * r / t.rotations, ca = std::cos(a), sa = std::sin(a);
      // view = R (M p - c) + c, where M mirrors x about the centre (p.x -> 2c - p.x).
      const double sx = m ? -1 : 1;
      const std::array<double, 6> A = {ca * sx, sa, c - ca * c - sa * c + (m ? ca * 2 * c : 0),
                                       -sa * sx, ca, c + sa * c - ca * c - (m ? sa * 2 * c : 0)};
      cv::Mat v;
      if (m == 0 && r == 0) {
        v = input;
      } else {
        const cv::Matx23d M(A[0], A[1], A[2], A[3], A[4], A[5]);
        cv::warpAffine(input, v, M, input.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      }
      views.push_back(v);
      maps->push_back(A);
    }
  }
  return views;
}

GraspRect MergeTestTimeViews(const std::vector<GraspRect>& predictions,
                             const std::vector<std::array<double, 6>>& maps) {
  if (predictions.empty() || predictions.size() != maps.size())
    throw Error("test-time augmentation: " + std::to_string(predictions.size()) + " predictions for " +
                std::to_string(maps.size()) + " views");
  double x = 0, y = 0, w = 0, h = 0, c2 = 0, s2 = 0;
  for (size_t i = 0; i < predictions.size(); ++i) {
    const std::array<double, 6>& A = maps[i];
    // The inverse of the map [a b; d e] p + (tx, ty), applied to the corners.
    const double det = A[0] * A[4] - A[1] * A[3];
    Corners back;
    const Corners view = ToCorners(predictions[i]);
    for (int q = 0; q < 4; ++q) {
      const double u = view[q].x - A[2], v = view[q].y - A[5];
      back[q] = Point2{(A[4] * u - A[1] * v) / det, (-A[3] * u + A[0] * v) / det};
    }
    const GraspRect r = FromCorners(back);
    x += r.x;
    y += r.y;
    w += r.w;
    h += r.h;
    c2 += std::cos(2 * r.theta);
    s2 += std::sin(2 * r.theta);
  }
  const double n = static_cast<double>(predictions.size());
  return {x / n, y / n, w / n, h / n, 0.5 * std::atan2(s2, c2)};
}

}  // namespace graspvs
