#include "graspvs/data/resize_area.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace graspvs {
namespace {

cv::Mat OpenCv(const cv::Mat& src, cv::Size size) {
  cv::Mat out;
  cv::resize(src, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(ResizeArea, EqualsOpenCvOnRandomImagesOfManySizes) {
  cv::RNG rng(17);
  int compared = 0;
  for (int cn = 1; cn <= 4; ++cn)
    for (const cv::Size from : {cv::Size(320, 320), cv::Size(97, 61), cv::Size(640, 480), cv::Size(33, 200)})
      for (const cv::Size to : {cv::Size(224, 224), cv::Size(50, 40), cv::Size(31, 17), cv::Size(7, 130), cv::Size(1, 1)}) {
        if (to.width > from.width || to.height > from.height) continue;
        cv::Mat src(from, CV_8UC(cn));
        rng.fill(src, cv::RNG::UNIFORM, 0, 256);
        cv::Mat mine;
        ResizeArea(src, mine, to);
        EXPECT_TRUE(Same(mine, OpenCv(src, to))) << cn << " channels, " << from << " -> " << to;
        ++compared;
      }
  EXPECT_GE(compared, 60);
}

// The grasp CNN's input: every Cornell sample photo's 320 px window to 224 px, and the whole
// photo to the 320 x 240 of eval's montage, as cv::resize gives them to training and predict.
TEST(ResizeArea, EqualsOpenCvOnEveryCornellWindow) {
  int images = 0;
  for (const auto& e : std::filesystem::directory_iterator(GRASPVS_SAMPLE_DIR)) {
    if (e.path().extension() != ".png") continue;
    const cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << e.path();
    const cv::Mat window = img(cv::Rect(160, 80, 320, 320));
    cv::Mat mine;
    ResizeArea(window, mine, {224, 224});
    ASSERT_TRUE(Same(mine, OpenCv(window, {224, 224}))) << e.path();
    ResizeArea(img, mine, {330, 250});
    ASSERT_TRUE(Same(mine, OpenCv(img, {330, 250}))) << e.path();
    ++images;
  }
  EXPECT_GE(images, 85);
}

TEST(ResizeArea, LeavesOtherCasesToOpenCvAndMayWriteIntoItsSource) {
  cv::Mat src(40, 60, CV_8UC3);
  cv::randu(src, 0, 256);
  for (const cv::Size to : {cv::Size(30, 20), cv::Size(60, 40), cv::Size(90, 50), cv::Size(20, 45)}) {
    cv::Mat mine;
    ResizeArea(src, mine, to);  // integer factor, the same size, enlarging, mixed
    EXPECT_TRUE(Same(mine, OpenCv(src, to))) << to;
  }
  cv::Mat f(40, 60, CV_32FC1);
  cv::randu(f, 0, 1);
  cv::Mat mine;
  ResizeArea(f, mine, {25, 17});
  EXPECT_TRUE(Same(mine, OpenCv(f, {25, 17})));
  cv::Mat self = src.clone();
  ResizeArea(self, self, {23, 17});
  EXPECT_TRUE(Same(self, OpenCv(src, {23, 17})));
}

}  // namespace
}  // namespace graspvs
