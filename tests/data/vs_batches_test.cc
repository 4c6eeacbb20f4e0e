#include "graspvs/data/vs_batches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "graspvs/common/error.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/vs_scene.h"
#include "graspvs/geometry/camera.h"
#include "graspvs/geometry/pose.h"
#include "test_util.h"

namespace graspvs {
namespace {

// A scene folder "s" of three 64x36 views at the poses of `labels` (Labels.txt lines), view i
// drawn by view(i).
void WriteThreeViews(const test::TempDir& tmp, const std::string& labels, const std::function<cv::Mat(int)>& view) {
  std::filesystem::create_directories(tmp / "s");
  tmp.Write("s/Labels.txt", labels);
  for (int i = 0; i < 3; ++i) cv::imwrite(tmp / ("s/" + std::to_string(i) + ".png"), view(i));
}

// One scene of three hand-made views, each a flat colour, at known poses: view 1 is view 0
// moved 2 cm along the base x axis, view 2 is view 0 turned 10 degrees about the optical axis.
void WriteScene(const test::TempDir& tmp) {
  const cv::Scalar colours[3] = {{10, 20, 30}, {200, 100, 0}, {0, 255, 128}};
  WriteThreeViews(tmp,
                  "0 0.30 0.30 0.50 180 0 90\n"
                  "1 0.32 0.30 0.50 180 0 90\n"
                  "2 0.30 0.30 0.50 180 0 100\n",
                  [&](int i) { return cv::Mat(36, 64, CV_8UC3, colours[i]); });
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

// MirrorLabel's claim, end to end: the views of a table mirrored about the reference camera's
// y-z plane (its photo flipped left-right), from the mirrored poses M H S (M = P S P^-1 the
// world's mirror, S = diag(-1, 1, 1)), are the views flipped; and the label of two mirrored
// poses is MirrorLabel's. Likewise up-down with S = diag(1, -1, 1).
TEST(VsBatches, MirroredViewsAreTheViewsOfTheMirroredTableWithTheMirroredLabel) {
  CameraIntrinsics k;
  k.cx = (k.width - 1) / 2.0;  // the flip's centre in pixel indices: the mirror is then exact
  k.cy = (k.height - 1) / 2.0;
  const Pose6 reference = {0.3, 0.3, 0.5, 180, 0, 90};
  const Eigen::Isometry3d P = PoseToMatrix(reference);
  cv::Mat noise(480, 640, CV_8UC3), texture;
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(noise, texture, cv::Size(0, 0), 6);
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  PlanarScene scene;
  scene.texture = texture;
  scene.width_m = 0.8;
  scene.centre = P.translation().head<2>();
  scene.u_axis = P.linear().col(0).head<2>().normalized();  // the photo's columns along the image x
  scene.v_axis = P.linear().col(1).head<2>().normalized();
  scene.object_box = cv::Rect2d(200, 150, 240, 180);
  // Two poses about the reference, every axis moved.
  auto about = [&](std::array<double, 6> d) {
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.translation() = Eigen::Vector3d(d[0], d[1], d[2]);
    D.linear() = (Eigen::AngleAxisd(d[3] * M_PI / 180, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(d[4] * M_PI / 180, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(d[5] * M_PI / 180, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    return P * D;
  };
  const Eigen::Isometry3d Hd = about({0.01, -0.012, 0.02, 1.5, -2, 3}), Hc = about({-0.015, 0.01, -0.03, -2, 2.5, -4});
  const auto label = [](const Eigen::Isometry3d& d, const Eigen::Isometry3d& c) {
    const Twist v = VelocityLabel(RelativePose(d, c));
    return std::array<double, 6>{v[0], v[1], v[2], v[3], v[4], v[5]};
  };
  for (const bool lr : {true, false}) {
    Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
    S.linear() = Eigen::Vector3d(lr ? -1 : 1, lr ? 1 : -1, 1).asDiagonal();
    const Eigen::Isometry3d M = P * S * P.inverse();
    auto mirrored = [&](const Eigen::Isometry3d& H) { return MatrixToPose(M * H * S); };
    PlanarScene mirror = scene;
    mirror.texture = cv::Mat();  // else the flip writes into the photo that `scene` shares
    cv::flip(texture, mirror.texture, lr ? 1 : 0);
    for (const Eigen::Isometry3d* H : {&Hd, &Hc}) {
      cv::Mat flipped;
      cv::flip(RenderGeometry(scene, k, MatrixToPose(*H)), flipped, lr ? 1 : 0);
      const double err = cv::norm(RenderGeometry(mirror, k, mirrored(*H)), flipped, cv::NORM_L1) / flipped.total() / 3;
      // Against the unmirrored pose the same photo is far off: the test can tell.
      const double off = cv::norm(RenderGeometry(mirror, k, MatrixToPose(*H)), flipped, cv::NORM_L1) / flipped.total() / 3;
      EXPECT_LT(err, 0.5) << (lr ? "left-right" : "up-down");
      EXPECT_GT(off, 10 * err + 2) << (lr ? "left-right" : "up-down");
    }
    const auto want = MirrorLabel(label(Hd, Hc), lr, !lr);
    const auto got = label(PoseToMatrix(mirrored(Hd)), PoseToMatrix(mirrored(Hc)));
    for (int a = 0; a < 6; ++a) EXPECT_NEAR(got[a], want[a], 1e-9) << "component " << a;
  }
  // Both mirrors are the half turn about the optical axis.
  const auto both = MirrorLabel({1, 2, 3, 4, 5, 6}, true, true);
  EXPECT_EQ(both, (std::array<double, 6>{-1, -2, 3, -4, -5, 6}));
}

// A scene of three views that a mirror changes (gradients and a bright corner).
void WriteGradientScene(const test::TempDir& tmp) {
  WriteThreeViews(tmp,
                  "0 0.30 0.30 0.50 180 0 90\n"
                  "1 0.32 0.31 0.49 181 -1 92\n"
                  "2 0.29 0.30 0.51 179 1 88\n",
                  [](int i) {
                    cv::Mat m(36, 64, CV_8UC3);
                    for (int y = 0; y < 36; ++y)
                      for (int x = 0; x < 64; ++x)
                        m.at<cv::Vec3b>(y, x) = cv::Vec3b(3 * x + 10 * i, 6 * y, 40 * i + x + y);
                    cv::rectangle(m, cv::Rect(2 + i, 2, 8, 6), cv::Scalar(255, 255, 255), cv::FILLED);
                    return m;
                  });
}

// Augmented pairs: each pair's two views get the same mirror (all four appear over seeds) and its
// label that mirror; one photometric draw for both views (a pair of one view stays one view
// twice); the draws are the seed's, so a resumed epoch sees the same batch.
TEST(VsBatches, AugmentedPairsShareOneMirrorAndOneDraw) {
  test::TempDir tmp;
  WriteGradientScene(tmp);
  const VsDataset ds = LoadVsDataset(tmp.path());
  const VsViewCache cache(ds, 64, 36);
  const int v0 = ViewOf(ds, 0), v1 = ViewOf(ds, 1), v2 = ViewOf(ds, 2);
  const std::vector<VsPair> pairs = {{0, v0, v1}, {0, v2, v1}, {0, v1, v1}};
  const std::vector<int64_t> order = {0, 1, 2};
  const std::array<double, 2> scale = {100, 180 / M_PI};
  const int64_t per = 36 * 64 * 3;
  auto input = [&](const cv::Mat& m) {
    std::vector<float> out(per);
    ImageToInput(m, out.data());
    return out;
  };
  auto slice = [&](const std::vector<float>& v, int i) { return std::vector<float>(v.begin() + i * per, v.begin() + (i + 1) * per); };
  VsPairAugment mirror;
  mirror.options.flip = true;
  std::set<int> codes;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    mirror.seed = seed;
    VsBatch b;
    FillVsBatch(ds, cache, pairs, order, 0, 3, scale, &b, &mirror);
    for (int i = 0; i < 2; ++i) {
      const VsPair& p = pairs[i];
      int found = -9;
      for (const int code : {2, 1, 0, -1}) {  // 2: as rendered
        cv::Mat d = cache.Get(0, p.desired).clone(), c = cache.Get(0, p.current).clone();
        if (code != 2) {
          cv::flip(d, d, code);
          cv::flip(c, c, code);
        }
        if (slice(b.desired, i) != input(d)) continue;
        EXPECT_EQ(slice(b.current, i), input(c)) << "seed " << seed << ": the current view mirrored otherwise";
        const auto want = MirrorLabel(PairLabel(ds, p), code == 1 || code == -1, code == 0 || code == -1);
        for (int a = 0; a < 6; ++a)
          EXPECT_FLOAT_EQ(b.targets[6 * i + a], static_cast<float>(want[a] * scale[a < 3 ? 0 : 1]));
        found = code;
      }
      EXPECT_NE(found, -9) << "seed " << seed << ": the desired view is no mirror of its own";
      codes.insert(found);
    }
  }
  EXPECT_EQ(codes, (std::set<int>{2, 1, 0, -1}));

  VsPairAugment photo;
  photo.options.brightness = 0.2;
  photo.options.contrast = 0.3;
  photo.options.saturation = 0.5;
  photo.options.channel_shuffle = true;
  photo.options.invert = 0.5;
  photo.seed = 11;
  VsBatch b1, b2, b3, plain;
  FillVsBatch(ds, cache, pairs, order, 0, 3, scale, &b1, &photo);
  FillVsBatch(ds, cache, pairs, order, 0, 3, scale, &b2, &photo);
  FillVsBatch(ds, cache, pairs, order, 0, 3, scale, &plain);
  EXPECT_EQ(b1.desired, b2.desired);
  EXPECT_EQ(b1.current, b2.current);
  EXPECT_EQ(b1.targets, plain.targets);  // photometric changes leave the label
  EXPECT_EQ(slice(b1.desired, 2), slice(b1.current, 2));  // pair {v1, v1}: one draw for both
  EXPECT_NE(b1.desired, plain.desired);
  photo.seed = 12;
  FillVsBatch(ds, cache, pairs, order, 0, 3, scale, &b3, &photo);
  EXPECT_NE(b3.desired, b1.desired);
  // The draw is the pair's, not its place in the batch: pair 1 alone gets what it got second.
  const std::vector<int64_t> one = {1};
  FillVsBatch(ds, cache, pairs, one, 0, 1, scale, &b3, &photo);
  photo.seed = 11;
  FillVsBatch(ds, cache, pairs, one, 0, 1, scale, &b3, &photo);
  EXPECT_EQ(b3.desired, slice(b1.desired, 1));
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
