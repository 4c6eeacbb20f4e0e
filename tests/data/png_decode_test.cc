#include "graspvs/data/png_decode.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"

namespace graspvs {
namespace {

std::string Bytes(const std::vector<uchar>& v) { return std::string(v.begin(), v.end()); }

cv::Mat Random(int w, int h, int type, unsigned seed) {
  cv::Mat m(h, w, type);
  cv::theRNG().state = seed;
  cv::randu(m, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(5, 5), 0);  // smooth, like a photo: filters have something to do
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// A PNG written by hand, every row with filter `filter` (0-4), so that each filter type of the
// spec is exercised (libpng's encoder picks its own). `pixels`: RGB, RGBA or grey, 8 bits.
// `last_filter`, when >= 0, is written as the last row's filter type instead (5 and up: invalid).
// `bad_adler` spoils the zlib stream's Adler-32 (the chunks' CRCs still match).
std::string HandPng(const cv::Mat& pixels, int filter, int interlace = 0, int last_filter = -1, bool bad_adler = false) {
  const int ch = pixels.channels(), colour = ch == 1 ? 0 : ch == 3 ? 2 : 6;
  const size_t n = size_t(pixels.cols) * ch;
  std::vector<unsigned char> raw;
  std::vector<unsigned char> prior(n, 0);
  for (int y = 0; y < pixels.rows; ++y) {
    const unsigned char* row = pixels.ptr<unsigned char>(y);
    raw.push_back(uint8_t(y + 1 == pixels.rows && last_filter >= 0 ? last_filter : filter));
    for (size_t i = 0; i < n; ++i) {
      const int a = i >= size_t(ch) ? row[i - ch] : 0, b = prior[i], c = i >= size_t(ch) ? prior[i - ch] : 0;
      int predict = 0;
      if (filter == 1) predict = a;
      if (filter == 2) predict = b;
      if (filter == 3) predict = (a + b) / 2;
      if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        predict = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      raw.push_back(uint8_t(row[i] - predict));
    }
    prior.assign(row, row + n);
  }
  uLongf zsize = compressBound(raw.size());
  std::vector<unsigned char> z(zsize);
  EXPECT_EQ(compress2(z.data(), &zsize, raw.data(), raw.size(), 6), Z_OK);
  z.resize(zsize);
  if (bad_adler) z.back() ^= 0x01;
  std::string png = "\x89PNG\r\n\x1a\n";
  auto chunk = [&png](const std::string& type, const std::string& data) {
    const uint32_t len = uint32_t(data.size());
    for (int s = 24; s >= 0; s -= 8) png.push_back(char((len >> s) & 0xFF));
    const std::string body = type + data;
    png += body;
    const uint32_t crc = uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size())));
    for (int s = 24; s >= 0; s -= 8) png.push_back(char((crc >> s) & 0xFF));
  };
  std::string ihdr;
  for (uint32_t v : {uint32_t(pixels.cols), uint32_t(pixels.rows)})
    for (int s = 24; s >= 0; s -= 8) ihdr.push_back(char((v >> s) & 0xFF));
  ihdr += std::string{char(8), char(colour), char(0), char(0), char(interlace)};
  chunk("IHDR", ihdr);
  chunk("tEXt", std::string("Comment\0hand-made", 17));  // an ancillary chunk to skip
  const size_t half = z.size() / 2;  // the data over two IDAT chunks
  chunk("IDAT", std::string(z.begin(), z.begin() + half));
  chunk("IDAT", std::string(z.begin() + half, z.end()));
  chunk("IEND", "");
  return png;
}

TEST(PngDecode, EveryFilterTypeAndColourTypeAsOpenCvDecodesIt) {
  for (int ch : {1, 3, 4}) {
    const cv::Mat pixels = Random(37, 23, CV_8UC(ch), 7u + ch);  // in the PNG's channel order
    for (int filter = 0; filter <= 4; ++filter) {
      SCOPED_TRACE("channels " + std::to_string(ch) + ", filter " + std::to_string(filter));
      const std::string png = HandPng(pixels, filter);
      const cv::Mat opencv = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
      ASSERT_FALSE(opencv.empty()) << "the hand-made PNG is not valid";
      cv::Mat expected;  // grey -> B = G = R; RGB(A) -> BGR, alpha dropped
      cv::cvtColor(pixels, expected, ch == 1 ? cv::COLOR_GRAY2BGR : ch == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGR);
      ASSERT_TRUE(Same(opencv, expected));
      cv::Mat fast;
      ASSERT_TRUE(DecodePngFast(png, &fast));
      EXPECT_TRUE(Same(fast, expected));
    }
  }
}

TEST(PngDecode, ARegionIsDecodedExactlyAndTheRestIsBlack) {
  for (int ch : {1, 3, 4}) {
    const cv::Mat pixels = Random(41, 29, CV_8UC(ch), 5u + ch);
    cv::Mat expected;
    cv::cvtColor(pixels, expected, ch == 1 ? cv::COLOR_GRAY2BGR : ch == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGR);
    for (int filter = 0; filter <= 4; ++filter) {
      SCOPED_TRACE("channels " + std::to_string(ch) + ", filter " + std::to_string(filter));
      const std::string png = HandPng(pixels, filter);
      // Inside, at an edge, the whole image, and a rectangle reaching past it (clipped).
      for (const cv::Rect r : {cv::Rect(7, 5, 20, 13), cv::Rect(0, 0, 9, 29), cv::Rect(0, 0, 41, 29), cv::Rect(30, 20, 40, 40)}) {
        cv::Size seen;
        cv::Mat fast;
        ASSERT_TRUE(DecodePngFast(png, &fast, [&](int w, int h) { seen = {w, h}; return r; }));
        EXPECT_EQ(seen, cv::Size(41, 29));
        ASSERT_EQ(fast.size(), expected.size());
        ASSERT_EQ(fast.type(), CV_8UC3);
        const cv::Rect in = r & cv::Rect(0, 0, 41, 29);
        EXPECT_TRUE(Same(fast(in), expected(in))) << r;
        cv::Mat outside = fast.clone();
        outside(in).setTo(cv::Scalar::all(0));
        EXPECT_EQ(cv::countNonZero(outside.reshape(1)), 0) << r;
      }
    }
  }
  // Rows below the region are still checked: a bad filter type in the last row is refused, as
  // OpenCV refuses it, and a region that misses the image is not taken.
  const cv::Mat rgb = Random(16, 12, CV_8UC3, 13u);
  const std::string bad_tail = HandPng(rgb, 1, 0, /*last_filter=*/5);
  cv::Mat out;
  EXPECT_FALSE(DecodePngFast(bad_tail, &out, [](int, int) { return cv::Rect(0, 0, 8, 4); }));
  EXPECT_THROW(DecodeImage(bad_tail, "tail.png", [](int, int) { return cv::Rect(0, 0, 8, 4); }), DataError);
  EXPECT_FALSE(DecodePngFast(HandPng(rgb, 1), &out, [](int, int) { return cv::Rect(20, 20, 4, 4); }));
  EXPECT_TRUE(out.empty());
}

TEST(PngDecode, OpenCvsOwnPngsAtEveryCompressionLevel) {
  for (int ch : {1, 3, 4}) {
    const cv::Mat img = Random(64, 40, CV_8UC(ch), 3u * ch);
    for (int level : {0, 1, 6, 9}) {
      std::vector<uchar> buf;
      ASSERT_TRUE(cv::imencode(".png", img, buf, {cv::IMWRITE_PNG_COMPRESSION, level}));
      cv::Mat fast;
      ASSERT_TRUE(DecodePngFast(Bytes(buf), &fast)) << ch << " channels, level " << level;
      EXPECT_TRUE(Same(fast, cv::imdecode(buf, cv::IMREAD_COLOR))) << ch << " channels, level " << level;
    }
  }
}

TEST(PngDecode, EveryCornellSampleImageAsOpenCvDecodesIt) {
  int images = 0;
  for (const auto& e : std::filesystem::directory_iterator(GRASPVS_SAMPLE_DIR)) {
    if (e.path().extension() != ".png") continue;
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    cv::Mat fast;
    ASSERT_TRUE(DecodePngFast(bytes, &fast)) << e.path();
    ASSERT_TRUE(Same(fast, cv::imread(e.path().string(), cv::IMREAD_COLOR))) << e.path();
    ++images;
  }
  EXPECT_GE(images, 85);
}

TEST(PngDecode, LeavesWhatItDoesNotTakeToOpenCv) {
  const cv::Mat rgb = Random(16, 12, CV_8UC3, 11u);
  cv::Mat out;
  // 16 bits per sample: not taken, and DecodeImage still decodes it through OpenCV.
  std::vector<uchar> buf16;
  cv::Mat img16;
  rgb.convertTo(img16, CV_16UC3, 257.0);
  ASSERT_TRUE(cv::imencode(".png", img16, buf16));
  EXPECT_FALSE(DecodePngFast(Bytes(buf16), &out));
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(Same(DecodeImage(Bytes(buf16), "16.png"), cv::imdecode(buf16, cv::IMREAD_COLOR)));
  // Interlaced (Adam7): not taken.
  EXPECT_FALSE(DecodePngFast(HandPng(rgb, 1, /*interlace=*/1), &out));
  // A damaged byte in the image data: the CRC no longer matches, not taken; OpenCV refuses it.
  std::string png = HandPng(rgb, 4);
  const size_t idat = png.find("IDAT");
  png[idat + 10] = char(png[idat + 10] ^ 0x40);
  EXPECT_FALSE(DecodePngFast(png, &out));
  EXPECT_THROW(DecodeImage(png, "damaged.png"), DataError);
  // The zlib stream's checksum wrong, every chunk's CRC right: not taken; OpenCV refuses it.
  const std::string bad_adler = HandPng(rgb, 2, 0, -1, /*bad_adler=*/true);
  EXPECT_FALSE(DecodePngFast(bad_adler, &out));
  EXPECT_TRUE(DecodePngFast(HandPng(rgb, 2), &out));
  out.release();
  // Cut short anywhere: never taken, never a crash.
  const std::string good = HandPng(rgb, 2);
  for (size_t cut = 0; cut < good.size(); cut += 7) EXPECT_FALSE(DecodePngFast(good.substr(0, cut), &out)) << cut;
  EXPECT_TRUE(out.empty());
  // A chunk type that is not four letters (found by fuzz_png: libpng refuses it, so must we).
  std::string odd = HandPng(rgb, 0);
  const size_t text = odd.find("tEXt");
  odd.replace(text, 4, "x\x9c\x63p");
  const uint32_t crc = uint32_t(crc32(0, reinterpret_cast<const Bytef*>(odd.data() + text), 4 + 17));  // tEXt holds 17 bytes
  for (int s = 24, i = 0; s >= 0; s -= 8, ++i) odd[text + 4 + 17 + i] = char((crc >> s) & 0xFF);
  EXPECT_FALSE(DecodePngFast(odd, &out));
  EXPECT_THROW(DecodeImage(odd, "odd.png"), DataError);
  // Not a PNG at all.
  EXPECT_FALSE(DecodePngFast("GIF89a", &out));
}

}  // namespace
}  // namespace graspvs
