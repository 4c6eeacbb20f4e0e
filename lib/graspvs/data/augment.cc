#include "graspvs/data/augment.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/rng.h"

namespace graspvs {

std::string AugmentOptions::Validate() const {
  if (!(rotation_deg >= 0 && rotation_deg <= 180)) return "augment.rotation_deg must be in [0, 180]";
  if (!(scale_min > 0 && scale_min <= scale_max && scale_max <= 4))
    return "augment.scale_min must be > 0 and <= augment.scale_max <= 4";
  if (!(brightness >= 0 && brightness < 1)) return "augment.brightness must be in [0, 1)";
  if (!(contrast >= 0 && contrast < 1)) return "augment.contrast must be in [0, 1)";
  if (!(saturation >= 0 && saturation <= 1)) return "augment.saturation must be in [0, 1]";
  return "";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

double UniformIn(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.Uniform01(); }

void Photometric(cv::Mat& bgr, const AugmentOptions& a, Rng& rng) {
  const double offset = UniformIn(rng, -a.brightness, a.brightness) * 255;
  const double gain = UniformIn(rng, 1 - a.contrast, 1 + a.contrast);
  const double colour = UniformIn(rng, 1 - a.saturation, 1 + a.saturation);
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  cv::Mat grey;
  cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  const double mean = cv::mean(grey)[0];
  f = grey + (f - grey) * colour;                   // saturation about the grey
  f = (f - cv::Scalar::all(mean)) * gain + cv::Scalar::all(mean + offset);  // contrast, brightness
  f.convertTo(bgr, CV_8UC3);  // saturates to [0, 255]
}

}  // namespace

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
    // p_input = S/2 + k R F (p - c): the window's centre stays at the input's centre.
    const double cx = in.ox + W / 2, cy = in.oy + W / 2;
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
  if (a.Photometric()) Photometric(out, a, rng);
  return out;
}

}  // namespace graspvs
