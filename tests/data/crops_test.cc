#include "graspvs/data/crops.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/splits.h"
#include "test_util.h"

namespace graspvs {
namespace {

const CornellDataset& Sample() {
  static const CornellDataset ds = LoadCornell(test::SampleDir());
  return ds;
}

std::vector<int> AllImages() {
  std::vector<int> v(Sample().images.size());
  std::iota(v.begin(), v.end(), 0);
  return v;
}

TEST(Crops, EveryLabelInsideEveryCrop) {
  const CropOptions o;
  const auto index = BuildCropIndex(Sample(), AllImages(), o);
  ASSERT_GT(index.size(), 0u);
  const double side = o.out_size;
  for (const CropInstance& in : index) {
    const CornellImage& im = Sample().images[in.image];
    ASSERT_GE(in.ox, 0);
    ASSERT_GE(in.oy, 0);
    ASSERT_LE(in.ox + o.window, im.width);
    ASSERT_LE(in.oy + o.window, im.height);
    ASSERT_GE(in.target, 0);
    ASSERT_LT(in.target, static_cast<int>(im.positives.size()));
    for (const auto& c : CropLabels(im, in, o))
      for (const auto& p : c) {
        ASSERT_GE(p.x, 0) << "pcd" << im.id << " at " << in.ox << "," << in.oy;
        ASSERT_GE(p.y, 0);
        ASSERT_LE(p.x, side);
        ASSERT_LE(p.y, side);
      }
  }
}

TEST(Crops, CountsPerImageMatchTheIndexAndTheGrid) {
  CropOptions o;
  const auto counts = CountCrops(Sample(), AllImages(), o);
  const auto index = BuildCropIndex(Sample(), AllImages(), o);
  std::map<int, int> per_image;
  for (const auto& in : index) ++per_image[in.image];
  for (size_t i = 0; i < counts.size(); ++i) EXPECT_EQ(per_image[i], counts[i]) << i;
  EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), 0L), 28714);  // stride 10.2
  // pcd0100: labels span x [251, 321], y [258.048, 350] (read off its cpos file).
  const CornellImage& im = Sample().images[0];
  const OffsetRange r = FeasibleOffsets(im, o);
  EXPECT_EQ(r.x_lo, 1);    // ceil(321 - 320)
  EXPECT_EQ(r.x_hi, 251);  // floor(251)
  EXPECT_EQ(r.y_lo, 30);   // ceil(350 - 320)
  EXPECT_EQ(r.y_hi, 160);  // the image bottom: 480 - 320 (258.048 is further down)
  o.stride = 1;
  EXPECT_EQ(CountCrops(Sample(), {0}, o)[0], (251 - 1 + 1) * (160 - 30 + 1));
  o.stride = 10;  // 250 / 10 -> 26 steps in x, 130 / 10 -> 14 in y
  EXPECT_EQ(CountCrops(Sample(), {0}, o)[0], 26 * 14);
}

TEST(Crops, TargetsAreSeededAndIndependentOfTheSubset) {
  CropOptions o;
  const auto all = BuildCropIndex(Sample(), AllImages(), o);
  const auto again = BuildCropIndex(Sample(), AllImages(), o);
  const auto just_5 = BuildCropIndex(Sample(), {5}, o);
  size_t first5 = 0;
  while (all[first5].image != 5) ++first5;
  for (size_t k = 0; k < just_5.size(); ++k) EXPECT_EQ(just_5[k].target, all[first5 + k].target);
  int differ = 0;
  o.seed = 1;
  const auto other = BuildCropIndex(Sample(), AllImages(), o);
  for (size_t k = 0; k < all.size(); ++k) {
    ASSERT_EQ(all[k].target, again[k].target);
    differ += all[k].target != other[k].target;
  }
  EXPECT_GT(differ, static_cast<int>(all.size()) / 3);  // a new seed redraws the targets
  // Targets cover every label of an image, not only the first.
  std::map<int, int> hist;
  for (const auto& in : all)
    if (in.image == 0) ++hist[in.target];
  EXPECT_EQ(hist.size(), Sample().images[0].positives.size());
}

TEST(Crops, CentralPositiveIsNearestTheMeanCentreByHand) {
  CornellImage im;
  EXPECT_EQ(CentralPositive(im), -1);
  // Centres (0, 0), (100, 0), (40, 0): mean (46.7, 0); the third is nearest.
  for (double x : {0.0, 100.0, 40.0}) im.positives.push_back(ToCorners({x, 0, 20, 10, 0.3}));
  EXPECT_EQ(CentralPositive(im), 2);
  // On the real sample: the chosen one is at least as near the mean as every other positive.
  for (const CornellImage& s : Sample().images) {
    const int c = CentralPositive(s);
    ASSERT_GE(c, 0) << s.id;
    double mx = 0, my = 0;
    for (const Corners& p : s.positives) mx += FromCorners(p).x / s.positives.size(), my += FromCorners(p).y / s.positives.size();
    const GraspRect best = FromCorners(s.positives[c]);
    for (const Corners& p : s.positives)
      EXPECT_LE(std::hypot(best.x - mx, best.y - my), std::hypot(FromCorners(p).x - mx, FromCorners(p).y - my) + 1e-9);
  }
}

TEST(Crops, CropIsTheResizedWindow) {
  const CropOptions o;
  const cv::Mat img = cv::imread(Sample().images[0].image_path, cv::IMREAD_COLOR);
  const CropInstance in{0, 40, 60, 0};
  const cv::Mat crop = MakeCrop(img, in, o);
  ASSERT_EQ(crop.rows, 224);
  ASSERT_EQ(crop.cols, 224);
  ASSERT_EQ(crop.type(), CV_8UC3);
  cv::Mat ref;
  cv::resize(img(cv::Rect(40, 60, 320, 320)), ref, {224, 224}, 0, 0, cv::INTER_AREA);
  EXPECT_EQ(cv::norm(crop, ref, cv::NORM_INF), 0);
  EXPECT_THROW(MakeCrop(img, {0, 321, 0, 0}, o), Error);
  // The labels move with the window: a corner at (ox, oy) maps to (0, 0).
  CornellImage probe;
  probe.positives = {{{{40, 60}, {360, 60}, {360, 380}, {40, 380}}}};
  const auto labels = CropLabels(probe, in, o);
  EXPECT_DOUBLE_EQ(labels[0][0].x, 0);
  EXPECT_DOUBLE_EQ(labels[0][2].x, 224);
  EXPECT_DOUBLE_EQ(labels[0][2].y, 224);
}

TEST(Crops, NoCropOfATestImageInTraining) {
  SplitOptions so;
  so.mode = SplitMode::kObjectWise;
  const Splits s = MakeSplits(Sample(), so);
  std::vector<int> train_idx;
  for (int id : s.train) train_idx.push_back(Sample().IndexOf(id));
  for (const auto& in : BuildCropIndex(Sample(), train_idx, CropOptions{}))
    ASSERT_FALSE(std::binary_search(s.test.begin(), s.test.end(), Sample().images[in.image].id));
}

TEST(Crops, OptionsValidateAndSmallImagesAreRejected) {
  CropOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.stride = 0.5;
  EXPECT_EQ(o.Validate(), "crop.stride must be >= 1 px");
  EXPECT_THROW(CountCrops(Sample(), {0}, o), OptionError);
  o = {};
  o.window = 500;  // taller than the 480 px images
  EXPECT_THROW(CountCrops(Sample(), {0}, o), DataError);
}

}  // namespace
}  // namespace graspvs
