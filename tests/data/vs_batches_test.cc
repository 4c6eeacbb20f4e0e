#include "graspvs/data/vs_batches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/geometry/pose.h"
#include "test_util.h"

namespace graspvs {
namespace {

// One scene of three hand-made 64x36 views, each a flat colour, at known poses: view 1 is view
// 0 moved 2 cm along the base x axis, view 2 is view 0 turned 10 degrees about the optical axis.
void WriteScene(const test::TempDir& tmp) {
  std::filesystem::create_directories(tmp / "s");
  tmp.Write("s/Labels.txt",
            "0 0.30 0.30 0.50 180 0 90\n"
            "1 0.32 0.30 0.50 180 0 90\n"
            "2 0.30 0.30 0.50 180 0 100\n");
  const cv::Scalar colours[3] = {{10, 20, 30}, {200, 100, 0}, {0, 255, 128}};
  for (int i = 0; i < 3; ++i)
    cv::imwrite(tmp / ("s/" + std::to_string(i) + ".png"), cv::Mat(36, 64, CV_8UC3, colours[i]));
}

int ViewOf(const VsDataset& ds, int n) {
  for (size_t v = 0; v < ds.scenes[0].views.size(); ++v)
    if (ds.scenes[0].views[v].n == n) return static_cast<int>(v);
  return -1;
}

TEST(VsBatches, LabelsFollowThePoses) {
  test::TempDir tmp;
  WriteScene(tmp);
  const VsDataset ds = LoadVsDataset(tmp.path());
  const int v0 = ViewOf(ds, 0), v1 = ViewOf(ds, 1), v2 = ViewOf(ds, 2);
  // At the desired pose: no motion.
  for (double x : PairLabel(ds, {0, v0, v0})) EXPECT_NEAR(x, 0, 1e-12);
  // A pure translation of 2 cm: a linear velocity of 2 cm/s at lambda = 1, no rotation.
  const auto t = PairLabel(ds, {0, v0, v1});
  EXPECT_NEAR(std::hypot(t[0], t[1], t[2]), 0.02, 1e-9);
  for (int a = 3; a < 6; ++a) EXPECT_NEAR(t[a], 0, 1e-12);
  // A turn of 10 degrees about the optical axis: |omega| = 10 deg/s, along the camera's z.
  const auto r = PairLabel(ds, {0, v0, v2});
  EXPECT_NEAR(std::hypot(r[3], r[4], r[5]), 10 * M_PI / 180, 1e-9);
  EXPECT_NEAR(std::abs(r[5]), 10 * M_PI / 180, 1e-9);
  // Swapping desired and current reverses the translation.
  const auto back = PairLabel(ds, {0, v1, v0});
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(std::abs(back[a]), std::abs(t[a]), 1e-9);
  EXPECT_NEAR(back[0] * t[0] + back[1] * t[1] + back[2] * t[2], -0.02 * 0.02, 1e-9);
}

TEST(VsBatches, FillGathersPairsInOrderAtTheCacheSize) {
  test::TempDir tmp;
  WriteScene(tmp);
  const VsDataset ds = LoadVsDataset(tmp.path());
  const VsViewCache cache(ds, 32, 18);  // half size: resized with INTER_AREA
  EXPECT_EQ(cache.Get(0, 0).size(), cv::Size(32, 18));
  const int v0 = ViewOf(ds, 0), v1 = ViewOf(ds, 1), v2 = ViewOf(ds, 2);
  const std::vector<VsPair> pairs = {{0, v0, v1}, {0, v1, v2}, {0, v2, v0}};
  const std::vector<int64_t> order = {2, 0, 1};
  const std::array<double, 2> scale = {100, 180 / M_PI};
  VsBatch b;
  FillVsBatch(ds, cache, pairs, order, 1, 3, scale, &b);  // order[1], order[2]: pairs 0, 1
  ASSERT_EQ(b.size, 2);
  EXPECT_EQ(b.width, 32);
  EXPECT_EQ(b.height, 18);
  ASSERT_EQ(b.desired.size(), 2u * 18 * 32 * 3);
  ASSERT_EQ(b.targets.size(), 12u);
  std::vector<float> expect(18 * 32 * 3);
  const int64_t per = 18 * 32 * 3;
  for (int i = 0; i < 2; ++i) {
    const VsPair& p = pairs[order[1 + i]];
    ImageToInput(cache.Get(0, p.desired), expect.data());
    EXPECT_TRUE(std::equal(expect.begin(), expect.end(), b.desired.begin() + i * per)) << "pair " << i;
    ImageToInput(cache.Get(0, p.current), expect.data());
    EXPECT_TRUE(std::equal(expect.begin(), expect.end(), b.current.begin() + i * per)) << "pair " << i;
    const auto label = PairLabel(ds, p);
    for (int a = 0; a < 6; ++a)
      EXPECT_FLOAT_EQ(b.targets[6 * i + a], static_cast<float>(label[a] * scale[a < 3 ? 0 : 1]));
  }
  // Flat colours survive the resize: view 1's blue channel (B = 200) in the first pair's current.
  EXPECT_FLOAT_EQ(b.current[2], 200 / 127.5f - 1);
}

TEST(VsBatches, AViewThatCannotBeDecodedNamesItsFile) {
  test::TempDir tmp;
  WriteScene(tmp);
  tmp.Write("s/1.png", "not a png");
  const VsDataset ds = LoadVsDataset(tmp.path());
  try {
    VsViewCache cache(ds, 32, 18);
    ADD_FAILURE() << "decoded a broken view";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("s/1.png: not an image OpenCV can decode"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspvs
