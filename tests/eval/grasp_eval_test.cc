// Grasp scoring on hand-made cases: a Cornell folder of two flat images with one labelled
// rectangle each, and stand-in networks whose answers are known, so every number is exact.
#include "graspvs/eval/grasp_eval.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace graspvs {
namespace {

struct HandMade {
  test::TempDir tmp;
  CornellDataset ds;
  HandMade() {
    for (const char* id : {"0100", "0101"})
      cv::imwrite(tmp / (std::string("pcd") + id + "r.png"), cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)));
    // Image 0: a 40 x 20 px horizontal grasp at the centre; image 1: one turned 90 degrees,
    // 60 px to the right of it.
    tmp.Write("pcd0100cpos.txt", "300 230\n340 230\n340 250\n300 250\n");
    tmp.Write("pcd0101cpos.txt", "370 220\n370 260\n350 260\n350 220\n");
    ds = LoadCornell(tmp.path());
  }
};

TEST(ScoreCrops, ExactOnAStandInNetwork) {
  const HandMade h;
  const ImageCache cache(h.ds);
  CropOptions crop;
  crop.stride = 1000;  // one window per image
  const std::vector<CropInstance> index = BuildCropIndex(h.ds, {0, 1}, crop);
  ASSERT_EQ(index.size(), 2u);
  const GraspTargetCodec codec{static_cast<double>(crop.out_size), GraspAngle::kTheta};
  // The network answers image 0's label, as its crop shows it, whatever it is given.
  const auto answer = codec.Encode(FromCorners(CropLabels(h.ds.images[0], index[0], crop)[0]));
  const auto other = codec.Encode(FromCorners(CropLabels(h.ds.images[1], index[1], crop)[0]));
  int calls = 0;
  const GraspForward forward = [&](const float*, int n) {
    ++calls;
    std::vector<float> out;
    for (int i = 0; i < n; ++i) out.insert(out.end(), answer.begin(), answer.begin() + 5);
    return out;
  };
  const SuccessRule rule;
  const CropScore s = ScoreCrops(forward, crop, codec, h.ds, cache, index, rule, /*batch_size=*/1);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(s.n, 2);
  EXPECT_DOUBLE_EQ(s.accuracy, 0.5);  // right on image 0, 90 degrees off on image 1
  double se = 0;
  for (int j = 0; j < 5; ++j) se += (answer[j] - other[j]) * (answer[j] - other[j]);
  EXPECT_NEAR(s.loss, se / 10, 1e-6);  // over 2 instances x 5 outputs; image 0 adds nothing
  // A network whose outputs do not fit the codec is an error, not a score.
  const GraspForward six = [](const float*, int n) { return std::vector<float>(6 * n, 0.f); };
  EXPECT_THROW(ScoreCrops(six, crop, codec, h.ds, cache, index, rule), Error);
}

TEST(ScoreImages, WholeImagesByTheCornellRule) {
  const HandMade h;
  const ImageCache cache(h.ds);
  const SuccessRule rule;
  // The detector answers image 0's label on every image.
  const GraspRect label0 = FromCorners(h.ds.images[0].positives[0]);
  const auto scores = ScoreImages([&](const cv::Mat& bgr) {
    EXPECT_EQ(bgr.size(), cv::Size(640, 480));  // the whole image, not a crop
    return label0;
  }, h.ds, cache, {1, 0}, rule);
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_EQ(scores[0].image, 1);
  EXPECT_FALSE(scores[0].match.success);  // 90 degrees from image 1's label
  EXPECT_EQ(scores[1].image, 0);
  EXPECT_TRUE(scores[1].match.success);
  EXPECT_NEAR(scores[1].match.best_jaccard, 1, 1e-9);
  // The same rectangle shifted by half its width: Jaccard 1/3, still above the 0.25 threshold.
  GraspRect shifted = label0;
  shifted.x += label0.w / 2;
  const auto half = ScoreImages([&](const cv::Mat&) { return shifted; }, h.ds, cache, {0}, rule);
  EXPECT_NEAR(half[0].match.best_jaccard, 1.0 / 3, 1e-6);
  EXPECT_TRUE(half[0].match.success);
}

}  // namespace
}  // namespace graspvs
