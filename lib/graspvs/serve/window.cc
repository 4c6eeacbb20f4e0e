#include "graspvs/serve/window.h"

#include <algorithm>
#include <cmath>

#include "graspvs/common/error.h"
#include "graspvs/data/resize_area.h"

namespace graspvs {

InputWindow CentredWindow(int width, int height, const CropOptions& crop) {
  InputWindow w;
  w.side = std::max(1, static_cast<int>(std::lround(std::min(width, height) *
                                                    static_cast<double>(crop.window) /
                                                    kCornellShortSide)));
  w.side = std::min({w.side, width, height});
  w.ox = (width - w.side) / 2;
  w.oy = (height - w.side) / 2;
  return w;
}

cv::Mat CutWindow(const cv::Mat& image, const InputWindow& w, const CropOptions& crop) {
  if (image.empty() || image.type() != CV_8UC3) throw Error("expected an 8-bit colour image");
  cv::Mat out;
  ResizeArea(image(w.Rect()), out, cv::Size(crop.out_size, crop.out_size));
  return out;
}

GraspRect WindowToImage(const GraspRect& r, const InputWindow& w, const CropOptions& crop) {
  const double s = static_cast<double>(w.side) / crop.out_size;
  return {r.x * s + w.ox, r.y * s + w.oy, r.w * s, r.h * s, r.theta};
}

}  // namespace graspvs
