#include "graspvs/data/image_io.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace graspvs {
namespace {

std::string Encoded(const std::string& ext, int w, int h) {
  std::vector<uchar> buf;
  cv::imencode(ext, cv::Mat(h, w, CV_8UC3, cv::Scalar(10, 20, 30)), buf);
  return std::string(buf.begin(), buf.end());
}

TEST(ImageIo, HeaderSizeOfPngAndJpegWithoutDecoding) {
  int w = 0, h = 0;
  ASSERT_TRUE(ImageHeaderSize(Encoded(".png", 37, 21), &w, &h));
  EXPECT_EQ(w, 37);
  EXPECT_EQ(h, 21);
  ASSERT_TRUE(ImageHeaderSize(Encoded(".jpg", 64, 48), &w, &h));
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  EXPECT_FALSE(ImageHeaderSize(Encoded(".bmp", 8, 8), &w, &h));  // other formats: decoded, then checked
  EXPECT_FALSE(ImageHeaderSize("\x89PNG\r\n\x1a\n", &w, &h));       // cut short
  EXPECT_FALSE(ImageHeaderSize(std::string("\xFF\xD8\xFF\xE0\x00", 5), &w, &h));
  EXPECT_FALSE(ImageHeaderSize("", &w, &h));
}

TEST(ImageIo, ThePixelLimitComesBeforeDecoding) {
  test::TempDir t;
  // A PNG whose header claims 20000 x 20000 pixels and holds nothing more: refused from the header.
  std::string png = Encoded(".png", 4, 4);
  const unsigned char size[8] = {0, 0, 0x4E, 0x20, 0, 0, 0x4E, 0x20};  // 20000, big-endian
  png.replace(16, 8, reinterpret_cast<const char*>(size), 8);
  t.Write("huge.png", png);
  try {
    ReadImage(t / "huge.png");
    FAIL() << "decoded a 400 Mpx claim";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.png: 20000 x 20000 pixels is over the limit of 50000000"),
              std::string::npos)
        << e.what();
  }
  t.Write("small.png", Encoded(".png", 30, 20));
  EXPECT_EQ(ReadImage(t / "small.png").size(), cv::Size(30, 20));
  const int64_t before = MaxImagePixels();
  SetMaxImagePixels(599);
  EXPECT_THROW(ReadImage(t / "small.png"), DataError);  // 600 px
  t.Write("small.bmp", Encoded(".bmp", 30, 20));
  EXPECT_THROW(ReadImage(t / "small.bmp"), DataError);  // checked after decoding
  SetMaxImagePixels(before);
  EXPECT_THROW(SetMaxImagePixels(0), OptionError);
  EXPECT_THROW(ReadImage(t / "missing.png"), DataError);
}

// Only the formats graspvs reads reach OpenCV: a DICOM file (GDCM's parser crashed on one that
// fuzz_image made) is refused by its first bytes, and the message names what is read.
TEST(ImageIo, FormatsBeyondTheListAreRefusedBeforeOpenCV) {
  std::string dicom(128, '\0');
  dicom += "DICM";
  dicom += std::string(64, '\xff');
  const std::string msg = test::ErrorMessage<DataError>([&] { DecodeImage(dicom, "scan.dcm"); });
  EXPECT_NE(msg.find("scan.dcm: not an image OpenCV can decode (graspvs reads PNG, JPEG, BMP, TIFF, PNM and WebP)"),
            std::string::npos) << msg;
  std::vector<uchar> buf;
  const cv::Mat img(6, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  for (const char* ext : {".bmp", ".tiff", ".ppm", ".jpg", ".webp"}) {
    ASSERT_TRUE(cv::imencode(ext, img, buf)) << ext;
    EXPECT_EQ(DecodeImage(std::string(buf.begin(), buf.end()), ext).size(), cv::Size(5, 6)) << ext;
  }
}

}  // namespace
}  // namespace graspvs
