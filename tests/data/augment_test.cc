#include "graspvs/data/augment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <set>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "graspvs/data/grasp_batches.h"
#include "test_util.h"

namespace graspvs {
namespace {

const CornellDataset& Sample() {
  static const CornellDataset ds = LoadCornell(test::SampleDir());
  return ds;
}

AugmentOptions Full() {
  AugmentOptions a;
  a.rotation_deg = 180;
  a.scale_min = 0.8;
  a.scale_max = 1.25;
  a.flip = true;
  a.brightness = 0.1;
  a.contrast = 0.2;
  a.saturation = 0.3;
  return a;
}

TEST(Augment, OffIsThePaperCropExactly) {
  const CropOptions crop;
  const CornellImage& im = Sample().images[5];
  const cv::Mat image = cv::imread(im.image_path);
  std::vector<int> one{5};
  const auto index = BuildCropIndex(Sample(), one, crop);
  std::vector<Corners> labels;
  const cv::Mat a = AugmentedCrop(image, im, index[3], crop, AugmentOptions{}, 42, &labels);
  EXPECT_EQ(cv::norm(a, MakeCrop(image, index[3], crop), cv::NORM_INF), 0);
  const auto expected = CropLabels(im, index[3], crop);
  ASSERT_EQ(labels.size(), expected.size());
  for (size_t i = 0; i < labels.size(); ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(labels[i][j].x, expected[i][j].x);
}

TEST(Augment, EveryPositiveStaysInsideTheCropUnderAnyDraw) {
  const CropOptions crop;
  std::vector<int> all(Sample().images.size());
  std::iota(all.begin(), all.end(), 0);
  CropOptions coarse = crop;
  coarse.stride = 60;
  const auto index = BuildCropIndex(Sample(), all, coarse);
  const AugmentOptions a = Full();
  ImageCache cache(Sample());
  std::vector<Corners> labels;
  double max_rotation_seen = 0;
  for (size_t i = 0; i < index.size(); ++i) {
    const CropInstance& in = index[i];
    const CornellImage& im = Sample().images[in.image];
    const cv::Mat out = AugmentedCrop(cache.Get(in.image), im, in, crop, a, Rng::Derive(1, i), &labels);
    ASSERT_EQ(out.rows, crop.out_size);
    ASSERT_EQ(out.cols, crop.out_size);
    ASSERT_EQ(labels.size(), im.positives.size());
    for (const auto& c : labels)
      for (const auto& p : c) {
        ASSERT_GE(p.x, 0) << "pcd" << im.id;
        ASSERT_GE(p.y, 0);
        ASSERT_LE(p.x, crop.out_size);
        ASSERT_LE(p.y, crop.out_size);
      }
    // Rectangles keep their shape: the map is a similarity (side ratio kept, angles kept).
    const GraspRect before = FromCorners(im.positives[0]), after = FromCorners(labels[0]);
    EXPECT_NEAR(after.w / after.h, before.w / before.h, 1e-6);
    max_rotation_seen = std::max(max_rotation_seen, std::fabs(std::remainder(after.theta - before.theta, M_PI)));
  }
  EXPECT_GT(max_rotation_seen, 1.2);  // draws span the half-turn
}

// The content moves with the labels: a bright square drawn at a rectangle's centre is found at
// the mapped rectangle's centre in the augmented crop.
TEST(Augment, ImageAndLabelsGoThroughOneMap) {
  CornellImage im = Sample().images[0];
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 40, 40));
  const GraspRect r = FromCorners(im.positives[0]);
  cv::rectangle(image, cv::Rect(static_cast<int>(r.x) - 3, static_cast<int>(r.y) - 3, 7, 7),
                cv::Scalar(255, 255, 255), cv::FILLED);
  const CropOptions crop;
  CropInstance in;
  const OffsetRange range = FeasibleOffsets(im, crop);
  in.ox = (range.x_lo + range.x_hi) / 2;
  in.oy = (range.y_lo + range.y_hi) / 2;
  AugmentOptions a = Full();
  a.brightness = a.contrast = a.saturation = 0;
  a.shift_px = 25;
  std::vector<Corners> labels;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const cv::Mat out = AugmentedCrop(image, im, in, crop, a, seed, &labels);
    const GraspRect m = FromCorners(labels[0]);
    const cv::Vec3b px = out.at<cv::Vec3b>(static_cast<int>(std::lround(m.y)), static_cast<int>(std::lround(m.x)));
    EXPECT_GT(px[0], 200) << "seed " << seed << " at " << m.x << "," << m.y;
  }
}

// augment.shift_px alone: every label moves by the same (dx, dy), at most shift_px source pixels
// (times the crop's scale) per axis, both ways, and spread over the range (not a few places).
TEST(Augment, ShiftMovesTheWindowWithinShiftPx) {
  const CornellImage& im = Sample().images[0];
  const cv::Mat image = cv::imread(im.image_path);
  const CropOptions crop;
  CropInstance in;
  const OffsetRange range = FeasibleOffsets(im, crop);
  in.ox = (range.x_lo + range.x_hi) / 2;
  in.oy = (range.y_lo + range.y_hi) / 2;
  const std::vector<Corners> still = CropLabels(im, in, crop);
  AugmentOptions a;
  a.shift_px = 20;
  EXPECT_TRUE(a.Geometric());
  const double most = a.shift_px * crop.Scale();
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  std::vector<Corners> labels;
  for (uint64_t seed = 0; seed < 64; ++seed) {
    AugmentedCrop(image, im, in, crop, a, seed, &labels);
    ASSERT_EQ(labels.size(), still.size());
    const double dx = labels[0][0].x - still[0][0].x, dy = labels[0][0].y - still[0][0].y;
    for (size_t i = 0; i < labels.size(); ++i)
      for (int j = 0; j < 4; ++j) {
        ASSERT_NEAR(labels[i][j].x - still[i][j].x, dx, 1e-9);
        ASSERT_NEAR(labels[i][j].y - still[i][j].y, dy, 1e-9);
      }
    ASSERT_LE(std::fabs(dx), most + 1e-9);
    ASSERT_LE(std::fabs(dy), most + 1e-9);
    lo_x = std::min(lo_x, dx), hi_x = std::max(hi_x, dx), lo_y = std::min(lo_y, dy), hi_y = std::max(hi_y, dy);
  }
  EXPECT_LT(lo_x, -0.7 * most);
  EXPECT_GT(hi_x, 0.7 * most);
  EXPECT_LT(lo_y, -0.7 * most);
  EXPECT_GT(hi_y, 0.7 * most);
}

TEST(Augment, DrawsAreAFunctionOfTheSeed) {
  const CornellImage& im = Sample().images[10];
  const cv::Mat image = cv::imread(im.image_path);
  const CropOptions crop;
  std::vector<int> one{10};
  const CropInstance in = BuildCropIndex(Sample(), one, crop)[0];
  std::vector<Corners> la, lb, lc;
  const cv::Mat a = AugmentedCrop(image, im, in, crop, Full(), 5, &la);
  const cv::Mat b = AugmentedCrop(image, im, in, crop, Full(), 5, &lb);
  const cv::Mat c = AugmentedCrop(image, im, in, crop, Full(), 6, &lc);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_EQ(la[0][0].x, lb[0][0].x);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0);
}

TEST(Augment, PhotometricChangesPixelsNotLabels) {
  const CornellImage& im = Sample().images[10];
  const cv::Mat image = cv::imread(im.image_path);
  const CropOptions crop;
  std::vector<int> one{10};
  const CropInstance in = BuildCropIndex(Sample(), one, crop)[0];
  AugmentOptions a;
  a.brightness = 0.2;
  a.contrast = 0.3;
  std::vector<Corners> labels;
  const cv::Mat out = AugmentedCrop(image, im, in, crop, a, 3, &labels);
  EXPECT_GT(cv::norm(out, MakeCrop(image, in, crop), cv::NORM_L1) / out.total(), 3.0);
  EXPECT_EQ(labels[0][2].y, CropLabels(im, in, crop)[0][2].y);
}

// The channel order and the negative, by hand on one pixel; one draw applied to two images
// changes them alike (a VS pair), about the mean it is given.
TEST(Augment, ChannelShuffleAndInvertByHandAndOneDrawForTwoImages) {
  PhotometricDraw d;
  d.channels = {2, 0, 1};  // out B <- in R, out G <- in B, out R <- in G
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));
  ApplyPhotometric(d, 0, &px);
  EXPECT_EQ(px.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 10, 20));
  d.invert = true;
  px = cv::Mat(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));
  ApplyPhotometric(d, 0, &px);
  EXPECT_EQ(px.at<cv::Vec3b>(0, 0), cv::Vec3b(225, 245, 235));
  // Gain 1.5 about the mean 100 with an offset of 10: 80 -> 100 + 1.5 * (80 - 100) + 10 = 80,
  // 120 -> 140, in both images, whatever their own means.
  d = {};
  d.gain = 1.5;
  d.offset = 10;
  cv::Mat a(2, 2, CV_8UC3, cv::Scalar::all(80)), b(2, 2, CV_8UC3, cv::Scalar::all(120));
  ApplyPhotometric(d, 100, &a);
  ApplyPhotometric(d, 100, &b);
  EXPECT_EQ(a.at<cv::Vec3b>(1, 1), cv::Vec3b(80, 80, 80));
  EXPECT_EQ(b.at<cv::Vec3b>(0, 1), cv::Vec3b(140, 140, 140));
  // Draws: every order of the three channels appears, and invert = p about p of the time.
  AugmentOptions o;
  o.channel_shuffle = true;
  o.invert = 0.25;
  std::set<std::array<int, 3>> orders;
  int inverted = 0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    Rng rng(seed);
    const PhotometricDraw x = DrawPhotometric(o, rng);
    orders.insert(x.channels);
    inverted += x.invert;
    std::array<int, 3> sorted = x.channels;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::array<int, 3>{0, 1, 2}));
  }
  EXPECT_EQ(orders.size(), 6u);
  EXPECT_NEAR(inverted / 400.0, 0.25, 0.07);
  // Without them the draw is the three uniforms as before (the grasp recipes' streams hold).
  o = {};
  o.brightness = 0.1;
  Rng r1(7), r2(7);
  const PhotometricDraw y = DrawPhotometric(o, r1);
  EXPECT_NEAR(y.offset, (-0.1 + 0.2 * r2.Uniform01()) * 255, 1e-9);
  EXPECT_EQ(y.channels, (std::array<int, 3>{0, 1, 2}));
  EXPECT_FALSE(y.invert);
}

TEST(Augment, OptionsValidate) {
  AugmentOptions a;
  EXPECT_EQ(a.Validate(), "");
  EXPECT_FALSE(a.Enabled());
  a.rotation_deg = 190;
  EXPECT_EQ(a.Validate(), "augment.rotation_deg must be in [0, 180]");
  a = {};
  a.scale_min = 1.2;
  EXPECT_EQ(a.Validate(), "augment.scale_min must be > 0 and <= augment.scale_max <= 4");
  a = {};
  a.contrast = 1.5;
  EXPECT_EQ(a.Validate(), "augment.contrast must be in [0, 1)");
  a = {};
  a.invert = 1.5;
  EXPECT_EQ(a.Validate(), "augment.invert must be in [0, 1]");
  a = {};
  a.shift_px = -1;
  EXPECT_EQ(a.Validate(), "augment.shift_px must be in [0, 1000] source pixels");
  a = {};
  a.channel_shuffle = true;
  EXPECT_TRUE(a.Photometric());
  EXPECT_FALSE(a.Geometric());
}

// The batch carries every positive for the nearest-target loss, padded by the first.
TEST(GraspBatches, AllTargetsHoldEveryPositive) {
  std::vector<int> all(Sample().images.size());
  std::iota(all.begin(), all.end(), 0);
  GraspSampling g;
  g.crop.stride = 80;
  g.all_targets = true;
  g.codec.angle = GraspAngle::kSinCos;
  const auto index = BuildCropIndex(Sample(), all, g.crop);
  std::vector<int64_t> order(index.size());
  std::iota(order.begin(), order.end(), 0);
  ImageCache cache(Sample());
  GraspBatch b;
  FillGraspBatch(Sample(), cache, index, order, 0, 16, g, &b);
  ASSERT_EQ(b.dims, 6);
  size_t most = 0;
  for (int i = 0; i < b.size; ++i) most = std::max(most, Sample().images[index[i].image].positives.size());
  ASSERT_EQ(b.max_targets, static_cast<int>(most));
  for (int i = 0; i < b.size; ++i) {
    const CornellImage& im = Sample().images[index[b.instances[i]].image];
    const auto labels = CropLabels(im, index[b.instances[i]], g.crop);
    for (int j = 0; j < b.max_targets; ++j) {
      const auto t = g.codec.Encode(FromCorners(labels[j < static_cast<int>(labels.size()) ? j : 0]));
      for (int d = 0; d < 6; ++d)
        ASSERT_FLOAT_EQ(b.all_targets[(static_cast<size_t>(i) * b.max_targets + j) * 6 + d], t[d]);
    }
    // The drawn target is one of them.
    const auto t = g.codec.Encode(FromCorners(labels[index[b.instances[i]].target]));
    for (int d = 0; d < 6; ++d) ASSERT_FLOAT_EQ(b.targets[i * 6 + d], t[d]);
  }
}

TEST(TestTimeAugment, ViewsAreTheMapsOfTheWindow) {
  // A dark window with one bright pixel: in every view the pixel sits where the view's map puts it.
  cv::Mat in(224, 224, CV_8UC3, cv::Scalar(0, 0, 0));
  in.at<cv::Vec3b>(50, 170) = {255, 255, 255};  // (x, y) = (170, 50)
  const TestTimeAugment t{8, true};
  EXPECT_EQ(t.Views(), 16);
  std::vector<std::array<double, 6>> maps;
  const auto views = TestTimeViews(in, t, &maps);
  ASSERT_EQ(views.size(), 16u);
  ASSERT_EQ(maps.size(), 16u);
  EXPECT_EQ(cv::norm(views[0], in, cv::NORM_INF), 0);  // the input itself first
  for (size_t i = 0; i < views.size(); ++i) {
    const auto& A = maps[i];
    const double x = A[0] * 170 + A[1] * 50 + A[2], y = A[3] * 170 + A[4] * 50 + A[5];
    cv::Point peak;
    cv::Mat grey;
    cv::cvtColor(views[i], grey, cv::COLOR_BGR2GRAY);
    cv::minMaxLoc(grey, nullptr, nullptr, nullptr, &peak);
    EXPECT_LE(std::hypot(peak.x - x, peak.y - y), 1.0) << "view " << i;
  }
  // View 2 is the quarter turn, view 8 the mirror: exact pixel moves.
  EXPECT_NEAR(maps[2][0], 0, 1e-12);
  EXPECT_NEAR(maps[8][0], -1, 1e-12);
}

TEST(TestTimeAugment, MergeUndoesEachViewsMap) {
  const TestTimeAugment t{8, true};
  const cv::Mat in(224, 224, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<std::array<double, 6>> maps;
  TestTimeViews(in, t, &maps);
  const GraspRect truth{120.5, 90.25, 50, 20, 0.3};
  const Corners c = ToCorners(truth);
  std::vector<GraspRect> seen;  // the rectangle as each view shows it: a perfect network's answers
  for (const auto& A : maps) {
    Corners v;
    for (int q = 0; q < 4; ++q) v[q] = Point2{A[0] * c[q].x + A[1] * c[q].y + A[2], A[3] * c[q].x + A[4] * c[q].y + A[5]};
    seen.push_back(FromCorners(v));
  }
  const GraspRect m = MergeTestTimeViews(seen, maps);
  EXPECT_NEAR(m.x, truth.x, 1e-9);
  EXPECT_NEAR(m.y, truth.y, 1e-9);
  EXPECT_NEAR(m.w, truth.w, 1e-9);
  EXPECT_NEAR(m.h, truth.h, 1e-9);
  EXPECT_NEAR(std::remainder(m.theta - truth.theta, M_PI), 0, 1e-9);
  // Two views that disagree by 90 degrees in angle average their centres.
  const std::vector<std::array<double, 6>> id = {maps[0], maps[0]};
  const GraspRect a{100, 100, 40, 20, 0.2}, b{110, 100, 40, 20, 0.2};
  EXPECT_NEAR(MergeTestTimeViews({a, b}, id).x, 105, 1e-9);
  EXPECT_THROW(MergeTestTimeViews({a}, id), Error);
  const TestTimeAugment none{0, false};
  EXPECT_EQ(none.Validate().rfind("predict.rotations", 0), 0u) << none.Validate();
  EXPECT_EQ(TestTimeAugment().Validate(), "");
}

}  // namespace
}  // namespace graspvs
