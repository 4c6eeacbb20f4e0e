// A PNG decoder for the common case, 2-3x faster than OpenCV's: a 640x480 camera frame decodes in
// ~3 ms instead of ~6.3 ms, most of which is zlib's inflate (libpng and libspng both use zlib);
// here libdeflate inflates, then the rows are unfiltered. It is what `graspvs serve` spends most of
// a grasp request on. DecodeImage (image_io.h) calls it first; it takes what it fully understands
// (8 bits, grey / RGB / RGBA, not interlaced, no palette or transparency chunk, every CRC right)
// and returns false for everything else, which OpenCV then decodes (or refuses) as before.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace graspvs {

// True and `bgr` (8-bit, 3 channels, as cv::imdecode(IMREAD_COLOR) gives it) when `bytes` is a PNG
// of the kind above; false, `bgr` untouched, otherwise. Never throws on bad bytes.
bool DecodePngFast(const std::string& bytes, cv::Mat* bgr);

}  // namespace graspvs
