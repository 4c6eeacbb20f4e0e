#include "graspvs/data/png_decode.h"

#include <isa-l/crc.h>
#include <isa-l/igzip_lib.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace graspvs {

namespace {

uint32_t Big32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

// One zlib stream, whole, into exactly `size` bytes: true only when it inflates to that size and
// its Adler-32 matches. ISA-L's igzip inflates these PNGs in 0.63x libdeflate's time (1.24 against
// 1.98 ms for a 640x480 Cornell photo; libdeflate was 0.55x zlib's).
bool InflateZlib(const std::string& in, unsigned char* out, size_t size) {
  if (in.size() > UINT32_MAX || size > UINT32_MAX || in.size() < 2) return false;  // igzip's counters are 32-bit
  // zlib's own header checks, which igzip does not make: deflate, a window of at most 32 KB, the
  // check bits, no preset dictionary (found by fuzz_png: igzip inflated what libpng refuses).
  const unsigned cmf = static_cast<unsigned char>(in[0]), flg = static_cast<unsigned char>(in[1]);
  if ((cmf & 0x0F) != 8 || (cmf >> 4) > 7 || (cmf * 256 + flg) % 31 != 0 || (flg & 0x20) != 0) return false;
  // 85 KB of tables: not on the stack, made once per thread that decodes
  thread_local const std::unique_ptr<inflate_state> held(new inflate_state);
  inflate_state& state = *held;
  isal_inflate_init(&state);
  state.crc_flag = ISAL_ZLIB;
  state.next_in = reinterpret_cast<uint8_t*>(const_cast<char*>(in.data()));
  state.avail_in = static_cast<uint32_t>(in.size());
  state.next_out = out;
  state.avail_out = static_cast<uint32_t>(size);
  return isal_inflate_stateless(&state) == ISAL_DECOMP_OK && state.avail_out == 0;
}

int Paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

// Undoes the PNG filter of one row in place (PNG spec section 9); `prior` is the previous row,
// already unfiltered (zeros for the first); B bytes per pixel. The left pixel (a) and the upper
// left (c) are carried in locals: reading them back from the row just written would chain every
// byte through a store-to-load round trip (2x slower here). False for an unknown filter type.
template <int B>
bool Unfilter(int type, unsigned char* row, const unsigned char* prior, size_t n) {
  int a[B] = {}, c[B] = {};
  switch (type) {
    case 0:
      return true;
    case 1:
      for (size_t i = 0; i < n; i += B)
        for (int k = 0; k < B; ++k) a[k] = row[i + k] = uint8_t(row[i + k] + a[k]);
      return true;
    case 2:
      for (size_t i = 0; i < n; ++i) row[i] = uint8_t(row[i] + prior[i]);
      return true;
    case 3:
      for (size_t i = 0; i < n; i += B)
        for (int k = 0; k < B; ++k) a[k] = row[i + k] = uint8_t(row[i + k] + ((a[k] + prior[i + k]) >> 1));
      return true;
    case 4:
      for (size_t i = 0; i < n; i += B)
        for (int k = 0; k < B; ++k) {
          const int b = prior[i + k];
          a[k] = row[i + k] = uint8_t(row[i + k] + Paeth(a[k], b, c[k]));
          c[k] = b;
        }
      return true;
    default:
      return false;
  }
}

bool Unfilter(int type, unsigned char* row, const unsigned char* prior, size_t n, int bpp) {
  return bpp == 1 ? Unfilter<1>(type, row, prior, n) : bpp == 3 ? Unfilter<3>(type, row, prior, n)
                                                                 : Unfilter<4>(type, row, prior, n);
}

}  // namespace

bool DecodePngFast(const std::string& bytes, cv::Mat* bgr, const DecodeRegion& region) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t size = bytes.size();
  if (size < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return false;
  uint32_t width = 0, height = 0;
  int channels = 0;
  std::string idat;
  idat.reserve(size);
  bool ended = false, seen_idat = false, after_idat = false;
  for (size_t at = 8; !ended;) {
    if (at + 12 > size) return false;  // truncated
    const uint32_t length = Big32(b + at);
    if (length > size - at - 12) return false;
    const unsigned char* type = b + at + 4;
    const unsigned char* data = b + at + 8;
    if (crc32_gzip_refl(0, type, length + 4) != Big32(data + length)) return false;
    for (int i = 0; i < 4; ++i)  // a chunk type is four ASCII letters (libpng refuses others)
      if (!((type[i] >= 'A' && type[i] <= 'Z') || (type[i] >= 'a' && type[i] <= 'z'))) return false;
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (at == 8) {  // IHDR first: 8-bit depth, grey (0), RGB (2) or RGBA (6), not interlaced
      if (name != "IHDR" || length != 13) return false;
      width = Big32(data);
      height = Big32(data + 4);
      const int depth = data[8], colour = data[9];
      if (depth != 8 || data[10] != 0 || data[11] != 0 || data[12] != 0) return false;
      channels = colour == 0 ? 1 : colour == 2 ? 3 : colour == 6 ? 4 : 0;
      if (channels == 0 || width == 0 || height == 0 || width > (1u << 24) || height > (1u << 24)) return false;
    } else if (name == "IDAT") {
      if (after_idat) return false;  // IDAT chunks must be consecutive
      seen_idat = true;
      idat.append(reinterpret_cast<const char*>(data), length);
    } else if (name == "IEND") {
      ended = true;
    } else if ((type[0] & 0x20) == 0 || name == "tRNS" || name == "eXIf") {
      return false;  // a critical chunk (PLTE, ...), transparency, orientation: OpenCV's to handle
    }
    after_idat = seen_idat && name != "IDAT";
    at += 12 + size_t(length);
  }
  const size_t stride = size_t(width) * channels + 1;  // each row: its filter type, then pixels
  const size_t total = stride * height;
  if (idat.empty() || total / height != stride || total > (size_t(1) << 34)) return false;
  const std::unique_ptr<unsigned char[]> raw(new unsigned char[total]);  // no zero fill: inflate writes it all
  if (!InflateZlib(idat, raw.get(), total)) return false;
  // Only the rows down to the region's last and the bytes up to its right edge are unfiltered.
  const cv::Rect full(0, 0, int(width), int(height));
  const cv::Rect keep = region ? region(int(width), int(height)) & full : full;
  if (keep.empty()) return false;
  const size_t row_bytes = size_t(keep.x + keep.width) * channels;
  const std::vector<unsigned char> zeros(stride, 0);
  for (size_t y = 0; y < size_t(keep.y + keep.height); ++y) {
    unsigned char* row = raw.get() + y * stride;
    const unsigned char* prior = y == 0 ? zeros.data() + 1 : row - stride + 1;
    if (!Unfilter(row[0], row + 1, prior, row_bytes, channels)) return false;
  }
  for (size_t y = keep.y + keep.height; y < height; ++y)  // the filter types below are still checked
    if (raw[y * stride] > 4) return false;
  const cv::Mat rows(int(height), int(width), CV_8UC(channels), raw.get() + 1, stride);
  const int code = channels == 1 ? cv::COLOR_GRAY2BGR : channels == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGR;
  if (keep == full) {
    cv::cvtColor(rows, *bgr, code);
  } else {
    *bgr = cv::Mat::zeros(int(height), int(width), CV_8UC3);
    cv::Mat inside = (*bgr)(keep);  // cvtColor writes into the region's view, not a new image
    cv::cvtColor(rows(keep), inside, code);
  }
  return true;
}

}  // namespace graspvs
