// The fast PNG decoder against OpenCV's, differentially: every chunk's CRC is recomputed first (a
// mutated byte would otherwise only ever test the CRC check), then whatever DecodePngFast takes
// must decode to exactly what cv::imdecode gives, and a region of it to the same pixels inside and
// black outside; anything else is a finding.
#include <opencv2/imgcodecs.hpp>
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <zlib.h>

#include "graspvs/data/image_io.h"
#include "graspvs/data/png_decode.h"

namespace {
uint32_t Big32(const std::string& b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 24) | (uint32_t(uint8_t(b[at + 1])) << 16) |
         (uint32_t(uint8_t(b[at + 2])) << 8) | uint32_t(uint8_t(b[at + 3]));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string png = std::string("\x89PNG\r\n\x1a\n") + std::string(reinterpret_cast<const char*>(data), size);
  for (size_t at = 8; at + 12 <= png.size();) {  // the input is the chunks; the signature is given
    const uint32_t length = Big32(png, at);
    if (length > png.size() - at - 12) break;
    const uint32_t crc = uint32_t(crc32(0, reinterpret_cast<const Bytef*>(png.data() + at + 4), length + 4));
    for (int i = 0; i < 4; ++i) png[at + 8 + length + i] = char((crc >> (24 - 8 * i)) & 0xFF);
    at += 12 + size_t(length);
  }
  int w = 0, h = 0;
  if (!graspvs::ImageHeaderSize(png, &w, &h) || int64_t(w) * h > (1 << 16)) return 0;  // as DecodeImage bounds it
  // A region (from the image's size, as a grasp request's window is): taken exactly when the whole
  // image is, equal to the whole decode inside, black outside.
  cv::Rect asked;
  cv::Mat part;
  const bool part_taken = graspvs::DecodePngFast(png, &part, [&](int iw, int ih) {
    asked = cv::Rect(iw / 4, ih / 5, std::max(1, iw / 2), std::max(1, ih / 2));
    return asked;
  });
  cv::Mat fast;
  if (!graspvs::DecodePngFast(png, &fast)) {
    if (part_taken) std::abort();  // the region decode took what the whole decode declines
    return 0;
  }
  if (!part_taken || part.size() != fast.size() || cv::norm(part(asked), fast(asked), cv::NORM_INF) != 0)
    std::abort();
  part(asked).setTo(cv::Scalar::all(0));
  if (cv::countNonZero(part.reshape(1)) != 0) std::abort();
  const cv::Mat opencv = cv::imdecode(cv::Mat(1, int(png.size()), CV_8U, png.data()), cv::IMREAD_COLOR);
  if (opencv.empty() || opencv.size() != fast.size() || opencv.type() != fast.type() ||
      cv::norm(opencv, fast, cv::NORM_INF) != 0)
    std::abort();  // the fast decoder took a PNG and decoded it otherwise than OpenCV (or OpenCV refuses it)
  return 0;
}
