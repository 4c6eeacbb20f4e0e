#include "graspvs/serve/window.h"

#include <gtest/gtest.h>

namespace graspvs {
namespace {

TEST(Window, CornellImageGetsTheTrainingGeometry) {
  const CropOptions crop;
  const InputWindow w = CentredWindow(640, 480, crop);
  EXPECT_EQ(w.ox, 160);
  EXPECT_EQ(w.oy, 80);
  EXPECT_EQ(w.side, 320);
  const InputWindow big = CentredWindow(1280, 960, crop);  // same field of view, twice the pixels
  EXPECT_EQ(big.side, 640);
  EXPECT_EQ(big.ox, 320);
  const InputWindow tall = CentredWindow(300, 900, crop);
  EXPECT_EQ(tall.side, 200);
  EXPECT_EQ(tall.oy, 350);
}

TEST(Window, MapsPredictionsBackToImagePixels) {
  const CropOptions crop;
  const InputWindow w = CentredWindow(640, 480, crop);
  const GraspRect r = WindowToImage({112, 112, 22.4, 11.2, 0.5}, w, crop);
  EXPECT_NEAR(r.x, 320, 1e-9);  // the input's centre is the image's centre
  EXPECT_NEAR(r.y, 240, 1e-9);
  EXPECT_NEAR(r.w, 32, 1e-9);   // 224 px of input span 320 px of image
  EXPECT_NEAR(r.h, 16, 1e-9);
  EXPECT_DOUBLE_EQ(r.theta, 0.5);
  const cv::Mat img(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat in = CutWindow(img, w, crop);
  EXPECT_EQ(in.rows, 224);
  EXPECT_EQ(in.cols, 224);
  EXPECT_EQ(in.at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
}

}  // namespace
}  // namespace graspvs
