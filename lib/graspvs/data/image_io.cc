#include "graspvs/data/image_io.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <limits>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/png_decode.h"

namespace graspvs {

namespace {
std::atomic<int64_t> g_max_pixels{50'000'000};

uint32_t Big32(const std::string& b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 24) | (uint32_t(uint8_t(b[at + 1])) << 16) |
         (uint32_t(uint8_t(b[at + 2])) << 8) | uint32_t(uint8_t(b[at + 3]));
}
uint32_t Big16(const std::string& b, size_t at) { return (uint32_t(uint8_t(b[at])) << 8) | uint8_t(b[at + 1]); }

// The formats graspvs hands to OpenCV, by their first bytes. OpenCV would try every decoder it was
// built with, DICOM (GDCM) and others among them, whose parsers are not ours to trust with outside
// input (fuzz_image found a crash inside GDCM).
bool IsReadableFormat(const std::string& b) {
  auto starts = [&](const char* magic, size_t n) { return b.size() >= n && b.compare(0, n, magic, n) == 0; };
  if (starts("\x89PNG\r\n\x1a\n", 8) || starts("\xFF\xD8\xFF", 3) || starts("BM", 2)) return true;
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return true;                           // TIFF
  if (b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return true;            // PNM
  return b.size() >= 12 && b.compare(0, 4, "RIFF") == 0 && b.compare(8, 4, "WEBP") == 0;  // WebP
}
}  // namespace

int64_t MaxImagePixels() { return g_max_pixels.load(); }
void SetMaxImagePixels(int64_t pixels) {
  if (pixels < 1) throw OptionError("--max-image-pixels must be >= 1");
  g_max_pixels = pixels;
}

bool ImageHeaderSize(const std::string& b, int* width, int* height) {
  // PNG: the signature, then the IHDR chunk: length, "IHDR", width, height (big-endian).
  if (b.size() >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && b.compare(12, 4, "IHDR") == 0) {
    const uint32_t w = Big32(b, 16), h = Big32(b, 20);
    if (w > INT32_MAX || h > INT32_MAX) return false;
    *width = static_cast<int>(w);
    *height = static_cast<int>(h);
    return true;
  }
  // JPEG: segments after SOI until a start-of-frame (SOF0-SOF15 but DHT C4, JPG C8, DAC CC).
  if (b.size() >= 4 && uint8_t(b[0]) == 0xFF && uint8_t(b[1]) == 0xD8) {
    size_t at = 2;
    while (at + 4 <= b.size()) {
      if (uint8_t(b[at]) != 0xFF) return false;
      const uint8_t marker = uint8_t(b[at + 1]);
      if (marker == 0xFF) {  // fill byte
        ++at;
        continue;
      }
      if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {  // no length
        at += 2;
        continue;
      }
      const uint32_t length = Big16(b, at + 2);
      if (length < 2) return false;
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        if (at + 9 > b.size()) return false;
        *height = static_cast<int>(Big16(b, at + 5));
        *width = static_cast<int>(Big16(b, at + 7));
        return true;
      }
      at += 2 + length;
    }
  }
  return false;
}

std::string ReadImageBytes(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw DataError(path + ": no such image file");
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw DataError(path + ": cannot read the image");
  return bytes;
}

cv::Mat ReadImage(const std::string& path) { return DecodeImage(ReadImageBytes(path), path); }

cv::Mat DecodeImage(const std::string& bytes, const std::string& path, const DecodeRegion& region) {
  if (bytes.empty()) throw DataError(path + ": empty, not an image");
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw DataError(path + ": over 2 GB, not an image graspvs decodes");
  int w = 0, h = 0;
  if (ImageHeaderSize(bytes, &w, &h) && static_cast<int64_t>(w) * h > MaxImagePixels())
    throw DataError(path + ": " + std::to_string(w) + " x " + std::to_string(h) + " pixels is over the limit of " +
                    std::to_string(MaxImagePixels()) + " (graspvs --max-image-pixels N)");
  cv::Mat img;
  if (DecodePngFast(bytes, &img, region)) return img;  // the header's size was checked above
  if (!IsReadableFormat(bytes))
    throw DataError(path + ": not an image OpenCV can decode (graspvs reads PNG, JPEG, BMP, TIFF, PNM and WebP)");
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
                       cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw DataError(path + ": cannot decode the image (" + e.err + ")");
  }
  if (img.empty()) throw DataError(path + ": not an image OpenCV can decode");
  if (static_cast<int64_t>(img.cols) * img.rows > MaxImagePixels())  // formats without a header check
    throw DataError(path + ": " + std::to_string(img.cols) + " x " + std::to_string(img.rows) +
                    " pixels is over the limit of " + std::to_string(MaxImagePixels()) + " (graspvs --max-image-pixels N)");
  return img;
}

}  // namespace graspvs
