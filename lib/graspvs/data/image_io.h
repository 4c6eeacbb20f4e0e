// Reading images from outside: the pixel count is checked from the file's header before any
// decoding (a 1.2 MB PNG can claim 20000 x 20000 pixels and take 1.4 GB to decode), and every
// failure is a DataError naming the file. No LibTorch.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "graspvs/data/png_decode.h"

namespace graspvs {

// The largest image (width x height) graspvs decodes: 50 Mpx by default (a 8-bit BGR image of
// 150 MB); `graspvs --max-image-pixels N` sets it for the process.
int64_t MaxImagePixels();
void SetMaxImagePixels(int64_t pixels);

// Width and height from a PNG or JPEG header (no decoding); false for other formats or a header
// too short to hold them.
bool ImageHeaderSize(const std::string& bytes, int* width, int* height);

// An image file's bytes, undecoded; DataError naming `path` when it is missing or unreadable.
std::string ReadImageBytes(const std::string& path);
// An 8-bit BGR image; DataError naming `path` when it is missing, not an image, or over the limit.
cv::Mat ReadImage(const std::string& path);
// The same for encoded bytes in memory (an HTTP body); `path` names them in errors. With
// `region`, pixels outside it may be black (png_decode.h: PNGs decode only what is read).
cv::Mat DecodeImage(const std::string& bytes, const std::string& path, const DecodeRegion& region = {});

}  // namespace graspvs
