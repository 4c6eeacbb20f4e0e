// Shrinking an 8-bit image by the pixel-area rule, bit-identical to
// cv::resize(src, dst, size, 0, 0, cv::INTER_AREA) and about 2x faster for the grasp CNN's input
// (a 320 px window to 224: 0.25 against 0.48 ms in OpenCV 4.6, whose loop for a non-integer factor carries
// every sum through memory). The same weight tables and the same float operations in the same
// order as OpenCV's resizeArea_, kept in registers, and a source row's horizontal pass reused
// by the two output rows that share it. Tested against cv::resize (data/resize_area_test.cc).
#pragma once

#include <opencv2/core.hpp>

namespace graspvs {

// `dst` = `src` (CV_8UC1..4) resized to `size`. Shrinking by a non-integer factor on both axes
// runs the code here; anything else (enlarging, integer factors, other depths) is cv::resize's.
void ResizeArea(const cv::Mat& src, cv::Mat& dst, cv::Size size);

}  // namespace graspvs
