// The rule that turns an image of any size into the grasp net's input, and the net's output back
// into that image's pixels. No LibTorch.
//
// Training crops are 320 px windows of 480 px-tall Cornell images: 2/3 of the short side. An
// image of any size is cut the same way: the centred square of side min(W, H) * window / 480,
// resized to out_size. For a 640x480 image that is the 320x320 window at (160, 80), exactly the
// training geometry. Predictions map back by p_image = p_crop * side / out_size + (ox, oy).
#pragma once

#include <opencv2/core.hpp>

#include "graspvs/data/crops.h"
#include "graspvs/geometry/rectangle.h"

namespace graspvs {

inline constexpr int kCornellShortSide = 480;

struct InputWindow {
  int ox = 0, oy = 0, side = 0;
  cv::Rect Rect() const { return {ox, oy, side, side}; }
};

InputWindow CentredWindow(int width, int height, const CropOptions& crop);
// The out_size x out_size BGR input for `image` (any size, 8-bit BGR).
cv::Mat CutWindow(const cv::Mat& image, const InputWindow& w, const CropOptions& crop);
// A rectangle in input pixels -> image pixels.
GraspRect WindowToImage(const GraspRect& r, const InputWindow& w, const CropOptions& crop);

}  // namespace graspvs
