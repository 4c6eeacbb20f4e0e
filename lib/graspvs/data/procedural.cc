#include "graspvs/data/procedural.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"

namespace graspvs {

cv::Mat DeadLeavesTexture(uint64_t seed, cv::Size size) {
  Rng rng(seed);
  cv::Mat canvas(size, CV_8UC3, cv::Scalar::all(static_cast<double>(rng.Uniform(256))));
  cv::Mat covered(size, CV_8UC1, cv::Scalar(0));
  const cv::Rect whole(0, 0, size.width, size.height);
  const double w = size.width, r_min = w / 200, r_max = w / 4;
  // r = (r_min^-2 - u (r_min^-2 - r_max^-2))^-1/2 inverts the distribution of the 1 / r^3 law.
  const double a = 1 / (r_min * r_min), b = 1 / (r_max * r_max);
  const int64_t pixels = static_cast<int64_t>(size.area());
  int64_t done = 0;
  for (int shapes = 0; shapes < 50000 && done < 0.995 * pixels; ++shapes) {
    const double r = 1 / std::sqrt(a - rng.Uniform01() * (a - b));
    const cv::Point2d c(rng.Uniform01() * w, rng.Uniform01() * size.height);
    const float turn = static_cast<float>(rng.Uniform01() * 180), aspect = static_cast<float>(0.4 + 0.6 * rng.Uniform01());
    const uint64_t kind = rng.Uniform(3);  // disc, rectangle, ellipse
    // A grey level with a tint, as surfaces are more often than pure hues.
    const double grey = rng.Uniform01() * 255;
    const cv::Vec3d colour(grey + 45 * rng.Normal(), grey + 45 * rng.Normal(), grey + 45 * rng.Normal());
    // A gradient across the shape, as light falling on a surface: up to 40 grey levels at its rim.
    const double gx = (rng.Uniform01() - 0.5) * 80 / r, gy = (rng.Uniform01() - 0.5) * 80 / r;
    const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(c.x - r) - 1, static_cast<int>(c.y - r) - 1),
                                  cv::Point(static_cast<int>(c.x + r) + 2, static_cast<int>(c.y + r) + 2)) & whole;
    if (roi.empty()) continue;
    cv::Mat mask(roi.size(), CV_8UC1, cv::Scalar(0));
    const cv::Point2f local(static_cast<float>(c.x - roi.x), static_cast<float>(c.y - roi.y));
    const cv::RotatedRect box(local, cv::Size2f(static_cast<float>(2 * r), static_cast<float>(2 * r) * aspect), turn);
    if (kind == 0) {
      cv::circle(mask, cv::Point(cvRound(local.x), cvRound(local.y)), cvRound(r), cv::Scalar(255), cv::FILLED, cv::LINE_AA);
    } else if (kind == 1) {
      cv::Point2f p[4];
      box.points(p);
      const std::vector<cv::Point> q{p[0], p[1], p[2], p[3]};
      cv::fillConvexPoly(mask, q, cv::Scalar(255), cv::LINE_AA);
    } else {
      cv::ellipse(mask, box, cv::Scalar(255), cv::FILLED, cv::LINE_AA);
    }
    for (int y = 0; y < roi.height; ++y) {
      const uint8_t* m = mask.ptr<uint8_t>(y);
      cv::Vec3b* px = canvas.ptr<cv::Vec3b>(roi.y + y) + roi.x;
      uint8_t* cov = covered.ptr<uint8_t>(roi.y + y) + roi.x;
      for (int x = 0; x < roi.width; ++x) {
        if (!m[x]) continue;
        const double shade = gx * (x - local.x) + gy * (y - local.y), alpha = m[x] / 255.0;
        for (int ch = 0; ch < 3; ++ch)
          px[x][ch] = cv::saturate_cast<uint8_t>((1 - alpha) * px[x][ch] + alpha * (colour[ch] + shade));
        if (!cov[x]) cov[x] = 1, ++done;
      }
    }
  }
  // Fine grain: detail down to the pixel, where the last millimetres of servoing are resolved.
  cv::Mat grain(size, CV_16SC3), out;
  cv::RNG cv_rng(Rng::Derive(seed, 1));
  cv_rng.fill(grain, cv::RNG::NORMAL, 0, 6);
  canvas.convertTo(out, CV_16SC3);
  out += grain;
  out.convertTo(out, CV_8UC3);
  return out;
}

uint64_t LeavesSeed(const std::string& text) {
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
    throw OptionError("leaves:" + text + ": the seed after 'leaves:' must be a whole number");
  return std::stoull(text);
}

}  // namespace graspvs
