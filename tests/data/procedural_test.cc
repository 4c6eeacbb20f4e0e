#include "graspvs/data/procedural.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/data/vs_dataset.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/data/vs_scene.h"
#include "test_util.h"

namespace graspvs {
namespace {

// The standard deviation of the image's grey levels after a Gaussian blur of `sigma` px, minus
// that after one of 2 sigma: how much detail lives at that scale.
double DetailAt(const cv::Mat& img, double sigma) {
  cv::Mat grey, a, b;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(grey, CV_32F);
  cv::GaussianBlur(grey, a, cv::Size(), sigma);
  cv::GaussianBlur(grey, b, cv::Size(), 2 * sigma);
  cv::Scalar mean, sd;
  cv::meanStdDev(a - b, mean, sd);
  return sd[0];
}

TEST(Procedural, DeadLeavesAreSeededAndCarryDetailAtEveryScale) {
  const cv::Mat a = DeadLeavesTexture(3, {640, 480}), again = DeadLeavesTexture(3, {640, 480});
  ASSERT_EQ(a.type(), CV_8UC3);
  ASSERT_EQ(a.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::norm(a, again, cv::NORM_INF), 0);  // a function of the seed alone
  EXPECT_GT(cv::norm(a, DeadLeavesTexture(4, {640, 480}), cv::NORM_L1) / a.total(), 20);
  // Detail from a pixel (the grain, the smallest shapes' edges) to a fifth of the width.
  for (double sigma : {0.7, 2.0, 8.0, 32.0}) EXPECT_GT(DetailAt(a, sigma), 2.0) << "sigma " << sigma;
  // Grey levels with tints: not pure hues, not all dark or all light.
  cv::Scalar mean, sd;
  cv::meanStdDev(a.reshape(1), mean, sd);
  EXPECT_GT(mean[0], 60);
  EXPECT_LT(mean[0], 200);
  EXPECT_GT(sd[0], 40);
}

TEST(Procedural, LeavesScenesAreNamedBySeedAndRoundTripThroughADataset) {
  EXPECT_EQ(LeavesSeed("12"), 12u);
  for (const char* bad : {"", "x", "-1", "1.5", "99999999999999999999"})
    EXPECT_NE(test::ErrorMessage([&] { LeavesSeed(bad); }).find("must be a whole number"), std::string::npos) << bad;
  EXPECT_EQ(ParseSceneSpec("leaves:7").kind, SceneKind::kLeaves);
  EXPECT_NE(test::ErrorMessage([&] { ParseSceneSpec("leaves:seven"); }).find("leaves:seven"), std::string::npos);
  // scenes.leaves N appends leaves:0 .. leaves:N-1 to the photos.
  const VsMakeOptions two = ReadVsMakeOptions(Config::Load("", {"scenes.leaves=2"}));
  const VsMakeOptions none = ReadVsMakeOptions(Config::Load(""));
  ASSERT_EQ(two.scenes.size(), none.scenes.size() + 2);
  EXPECT_EQ(two.scenes.back().kind, SceneKind::kLeaves);
  EXPECT_EQ(two.scenes.back().path, "1");
  EXPECT_NE(test::ErrorMessage<ConfigError>([] { ReadVsMakeOptions(Config::Load("", {"scenes.leaves=-1"})); })
                .find("scenes.leaves must be in [0, 100000]"),
            std::string::npos);
  const Pose6 reference{0.288, 0.344, 0.532, 175.8, -5.5, 90.0};
  const PlanarScene s = MakePlanarScene("7", SceneKind::kLeaves, 0.8, reference, 96);
  EXPECT_EQ(cv::norm(s.texture, DeadLeavesTexture(7, {1280, 960}), cv::NORM_INF), 0);
  EXPECT_EQ(s.object_box, cv::Rect2d(320, 240, 640, 480));  // the centre half, as for any photo but Cornell's
  // In a dataset: its folder holds the drawn texture and a manifest that gives the same scene back.
  test::TempDir tmp;
  tmp.Write("make.yaml", "scenes:\n  textures: [leaves:7]\n  width_m: 0.8\nposes: {high: 2, mid: 2, low: 2}\n");
  MakeVsDataset(ReadVsMakeOptions(Config::Load(tmp / "make.yaml")), tmp / "vs");
  const VsDataset ds = LoadVsDataset(tmp / "vs");
  ASSERT_EQ(ds.scenes.size(), 1u);
  EXPECT_EQ(ds.scenes[0].name, "00_leaves_7");
  EXPECT_EQ(ds.scenes[0].manifest.kind, SceneKind::kLeaves);
  const PlanarScene back = ManifestScene(ds.scenes[0]);
  EXPECT_EQ(cv::norm(back.texture, s.texture, cv::NORM_INF), 0);
  EXPECT_EQ(back.object_box, s.object_box);
}

}  // namespace
}  // namespace graspvs
