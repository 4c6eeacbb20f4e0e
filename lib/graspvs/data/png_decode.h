// A PNG decoder for the common case, 2-3x faster than OpenCV's: a 640x480 camera frame decodes in
// ~1.7 ms instead of ~4.6 ms, most of which is zlib's inflate (libpng and libspng both use zlib);
// here ISA-L's igzip inflates, then the rows are unfiltered. It is what `graspvs serve` spends most of
// a grasp request on. DecodeImage (image_io.h) calls it first; it takes what it fully understands
// (8 bits, grey / RGB / RGBA, not interlaced, no palette or transparency chunk, every CRC right)
// and returns false for everything else, which OpenCV then decodes (or refuses) as before.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace graspvs {

// The part of an image of the given size that its reader will look at (a grasp request's input
// window). Decoding spends what it saves outside it: PNG rows below it and columns right of it are
// not unfiltered (a pixel's filter reads only pixels above and left of it), and only the region is
// converted to BGR. The whole stream is still inflated and checked, so a damaged tail is an error.
using DecodeRegion = std::function<cv::Rect(int width, int height)>;

// True and `bgr` (8-bit, 3 channels, as cv::imdecode(IMREAD_COLOR) gives it) when `bytes` is a PNG
// of the kind above; false, `bgr` untouched, otherwise. Never throws on bad bytes. With `region`,
// `bgr` is still the image's full size, equal to imdecode's inside the region and black outside.
bool DecodePngFast(const std::string& bytes, cv::Mat* bgr, const DecodeRegion& region = {});

}  // namespace graspvs
