#include "graspvs/data/vs_scene.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/rng.h"
#include "test_util.h"

namespace graspvs {
namespace {

const Pose6 kReference{0.288, 0.344, 0.532, 175.8, -5.5, 90.0};

// A grey texture with one bright red texel block at (u, v): where it shows up locates the mapping.
std::string DotTexture(const test::TempDir& tmp, int u, int v) {
  cv::Mat t(480, 640, CV_8UC3, cv::Scalar(60, 120, 60));
  cv::rectangle(t, cv::Rect(u - 2, v - 2, 5, 5), cv::Scalar(0, 0, 255), cv::FILLED);
  const std::string path = tmp / "dot.png";
  cv::imwrite(path, t);
  return path;
}

cv::Point2d RedCentroid(const cv::Mat& img) {
  cv::Mat mask;
  cv::inRange(img, cv::Scalar(0, 0, 150), cv::Scalar(90, 90, 255), mask);
  const cv::Moments m = cv::moments(mask, true);
  EXPECT_GT(m.m00, 0) << "the red dot is not in the view";
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(VsScene, ReferenceAxisHitsTextureCentreUpright) {
  test::TempDir tmp;
  const PlanarScene s = MakePlanarScene(DotTexture(tmp, 320, 240), SceneKind::kSingle, 1.0, kReference, 96);
  const CameraIntrinsics k;
  Eigen::Vector2d px;
  ASSERT_TRUE(Project(k, kReference, s.TableAt(319.5, 239.5), &px));
  EXPECT_NEAR(px.x(), k.cx, 1e-6);
  EXPECT_NEAR(px.y(), k.cy, 1e-6);
  // Upright: texture +u goes to image +x, texture +v to image +y.
  Eigen::Vector2d pu, pv;
  ASSERT_TRUE(Project(k, kReference, s.TableAt(419.5, 239.5), &pu));
  ASSERT_TRUE(Project(k, kReference, s.TableAt(319.5, 339.5), &pv));
  EXPECT_GT(pu.x() - px.x(), 50);
  EXPECT_LT(std::abs(pu.y() - px.y()), 15);
  EXPECT_GT(pv.y() - px.y(), 50);
}

// A ray from the camera through pixel (x, y), intersected with the table, the relief box's top
// and its four sides; the nearest hit names what the pixel shows: -2 bare table, -1 the photo on
// the table, 0-3 a side, 4 the top.
int RayCastFace(const PlanarScene& s, const CameraIntrinsics& k, const Pose6& pose, double x, double y) {
  const Eigen::Isometry3d oHc = PoseToMatrix(pose);
  const Eigen::Vector3d C = oHc.translation();
  const Eigen::Vector3d d = oHc.linear() * Eigen::Vector3d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1);
  const double m = s.metres_per_px();
  const Eigen::Vector3d o = s.TableAt(0, 0);
  auto texture_uv = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = p.head<2>() - o.head<2>();
    return Eigen::Vector2d(q.dot(s.u_axis) / m, q.dot(s.v_axis) / m);
  };
  const cv::Rect2d& b = s.object_box;
  double best = 1e30;
  int face = -2;
  const double t_table = -C.z() / d.z();
  const Eigen::Vector2d uv = texture_uv(C + t_table * d);
  best = t_table;
  if (uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() <= s.texture.cols - 0.5 && uv.y() <= s.texture.rows - 0.5) face = -1;
  const double t_top = (s.relief_m - C.z()) / d.z();
  const Eigen::Vector2d tuv = texture_uv(C + t_top * d);
  if (t_top > 0 && t_top < best && tuv.x() >= b.x && tuv.x() <= b.x + b.width && tuv.y() >= b.y &&
      tuv.y() <= b.y + b.height)
    best = t_top, face = 4;
  const double us[4] = {b.x, b.x + b.width, b.x + b.width, b.x}, vs[4] = {b.y, b.y, b.y + b.height, b.y + b.height};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = s.TableAt(us[i], vs[i]), q = s.TableAt(us[(i + 1) % 4], vs[(i + 1) % 4]);
    const Eigen::Vector3d n = (q - p).cross(Eigen::Vector3d::UnitZ());
    const double t = n.dot(p - C) / n.dot(d);
    const Eigen::Vector3d X = C + t * d;
    const double along = (X - p).dot(q - p) / (q - p).squaredNorm();
    if (t > 0 && t < best && along >= 0 && along <= 1 && X.z() >= 0 && X.z() <= s.relief_m) best = t, face = i;
  }
  return face;
}

TEST(VsScene, ReliefRenderMatchesRayCasting) {
  test::TempDir tmp;
  // Green photo, red object box (a non-Cornell name: the central half), so that each face
  // has its own colour: the sides the box's red times their shade.
  cv::Mat t(240, 320, CV_8UC3, cv::Scalar(0, 160, 0));
  t(cv::Rect(80, 60, 160, 120)).setTo(cv::Scalar(0, 0, 200));
  cv::imwrite(tmp / "relief.png", t);
  PlanarScene s = MakePlanarScene(tmp / "relief.png", SceneKind::kSingle, 0.3, kReference, 96);
  s.relief_m = 0.1;
  const CameraIntrinsics k;
  auto expected = [&](int face) {
    if (face == -2) return cv::Vec3b(96, 96, 96);
    if (face == -1) return cv::Vec3b(0, 160, 0);
    if (face == 4) return cv::Vec3b(0, 0, 200);
    return cv::Vec3b(0, 0, cv::saturate_cast<uint8_t>(200 * ReliefSideShade(face)));
  };
  Rng rng(7);
  std::array<int, 4> side_seen{};
  for (int trial = 0; trial < 6; ++trial) {
    // A camera 0.2 m beside the box, 0.45 m up, looking at it from all round (so that its
    // sides show), with its own twist about the optical axis.
    const double phi = trial * M_PI / 3 + 0.3 * rng.Normal();
    const Eigen::Vector3d target = s.ObjectAt(159.5, 119.5);
    const Eigen::Vector3d at = target + Eigen::Vector3d(0.2 * std::cos(phi), 0.2 * std::sin(phi), 0.35);
    Eigen::Isometry3d oHc = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d z = (target - at).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    oHc.linear() << x, z.cross(x), z;
    oHc.translation() = at;
    oHc.linear() = oHc.linear() * Eigen::AngleAxisd(rng.Normal(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Pose6 pose = MatrixToPose(oHc);
    const cv::Mat img = RenderGeometry(s, k, pose);
    int compared = 0, matched = 0;
    std::array<int, 7> seen{};  // by face + 2
    for (int y = 2; y < k.height - 2; y += 2)
      for (int x = 2; x < k.width - 2; x += 2) {
        const int face = RayCastFace(s, k, pose, x, y);
        bool interior = true;  // the pixel's neighbours 1.5 px away show the same face
        for (const auto& [dx, dy] : {std::pair{-1.5, -1.5}, {1.5, -1.5}, {-1.5, 1.5}, {1.5, 1.5}})
          interior = interior && RayCastFace(s, k, pose, x + dx, y + dy) == face;
        if (!interior) continue;
        ++compared;
        ++seen[face + 2];
        const cv::Vec3b got = img.at<cv::Vec3b>(y, x), want = expected(face);
        matched += std::abs(got[0] - want[0]) <= 2 && std::abs(got[1] - want[1]) <= 2 && std::abs(got[2] - want[2]) <= 2;
      }
    EXPECT_GE(matched, 0.999 * compared) << "trial " << trial;
    EXPECT_GT(seen[6], 2000) << "trial " << trial << ": the top";
    EXPECT_GT(seen[2] + seen[3] + seen[4] + seen[5], 300) << "trial " << trial << ": the sides";
    for (int side = 0; side < 4; ++side) side_seen[side] += seen[side + 2];
  }
  for (int side = 0; side < 4; ++side) EXPECT_GT(side_seen[side], 300) << "side " << side;
  // The top is where ObjectAt says, not where the flat photo's box would be.
  Pose6 beside = kReference;
  beside[0] += 0.1;
  Eigen::Vector2d top, flat;
  ASSERT_TRUE(Project(k, beside, s.ObjectAt(160, 120), &top));
  ASSERT_TRUE(Project(k, beside, s.TableAt(160, 120), &flat));
  EXPECT_GT((top - flat).norm(), 8);  // 15 px of parallax for a level camera
  EXPECT_EQ(RayCastFace(s, k, beside, top.x(), top.y()), 4);
  EXPECT_EQ(RenderGeometry(s, k, beside).at<cv::Vec3b>(cvRound(top.y()), cvRound(top.x())), expected(4));
  // No relief: the flat photo, exactly.
  PlanarScene flat_scene = s;
  flat_scene.relief_m = 0;
  const PlanarScene plain = MakePlanarScene(tmp / "relief.png", SceneKind::kSingle, 0.3, kReference, 96);
  EXPECT_EQ(cv::norm(RenderGeometry(flat_scene, k, beside), RenderGeometry(plain, k, beside), cv::NORM_INF), 0);
}

TEST(VsScene, HomographyIsTheRayPlaneIntersection) {
  test::TempDir tmp;
  const PlanarScene s = MakePlanarScene(DotTexture(tmp, 320, 240), SceneKind::kBook, 0.8, kReference, 96);
  const CameraIntrinsics k;
  Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Pose6 pose = kReference;
    for (int a = 0; a < 6; ++a) pose[a] += (a < 3 ? 0.05 : 4.0) * rng.Normal();
    const Eigen::Matrix3d H = TextureToImage(s, k, pose);
    const Eigen::Isometry3d oHc = PoseToMatrix(pose);
    for (int i = 0; i < 10; ++i) {
      // Back-project a pixel, intersect the ray with z = 0, express the hit in texture pixels.
      const double x = rng.Uniform01() * k.width, y = rng.Uniform01() * k.height;
      const Eigen::Vector3d ray = oHc.linear() * Eigen::Vector3d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1);
      const Eigen::Vector3d hit = oHc.translation() - oHc.translation().z() / ray.z() * ray;
      const Eigen::Vector2d d = hit.head<2>() - s.TableAt(0, 0).head<2>();
      const double u = d.dot(s.u_axis) / s.metres_per_px(), v = d.dot(s.v_axis) / s.metres_per_px();
      const Eigen::Vector3d p = H * Eigen::Vector3d(u, v, 1);
      EXPECT_NEAR(p.x() / p.z(), x, 1e-6);
      EXPECT_NEAR(p.y() / p.z(), y, 1e-6);
    }
  }
}

TEST(VsScene, RenderedTexelLandsWhereItProjects) {
  test::TempDir tmp;
  const PlanarScene s = MakePlanarScene(DotTexture(tmp, 250, 200), SceneKind::kSingle, 1.0, kReference, 96);
  const CameraIntrinsics k;
  Rng rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    Pose6 pose = kReference;
    for (int a = 0; a < 6; ++a) pose[a] += (a < 3 ? 0.03 : 2.0) * rng.Normal();
    Eigen::Vector2d px;
    ASSERT_TRUE(Project(k, pose, s.TableAt(250, 200), &px));
    const cv::Point2d c = RedCentroid(RenderGeometry(s, k, pose));
    EXPECT_NEAR(c.x, px.x(), 0.6);
    EXPECT_NEAR(c.y, px.y(), 0.6);
  }
}

TEST(VsScene, ObjectVisibilityAndBackground) {
  test::TempDir tmp;
  PlanarScene s = MakePlanarScene(DotTexture(tmp, 320, 240), SceneKind::kSingle, 1.0, kReference, 77);
  s.object_box = cv::Rect2d(280, 200, 80, 80);
  const CameraIntrinsics k;
  EXPECT_EQ(VisibleObjectFraction(s, k, kReference), 1.0);
  Pose6 away = kReference;
  away[0] += 0.6;  // 60 cm sideways: the object is out of view
  EXPECT_EQ(VisibleObjectFraction(s, k, away), 0.0);
  const cv::Mat img = RenderGeometry(s, k, away);
  EXPECT_EQ(img.at<cv::Vec3b>(180, 320), cv::Vec3b(77, 77, 77));  // the table beyond the photo
}

TEST(VsScene, PhotometricVariationIsSeededAndBounded) {
  test::TempDir tmp;
  const PlanarScene s = MakePlanarScene(DotTexture(tmp, 320, 240), SceneKind::kMultiple, 1.0, kReference, 96);
  const CameraIntrinsics k;
  const PhotometricOptions photo;
  const cv::Mat a = RenderView(s, k, kReference, photo, 11), b = RenderView(s, k, kReference, photo, 11);
  const cv::Mat c = RenderView(s, k, kReference, photo, 12);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0);
  PhotometricOptions none = PhotometricOptions().WithoutVariation();
  EXPECT_EQ(cv::norm(RenderView(s, k, kReference, none, 1), RenderGeometry(s, k, kReference), cv::NORM_INF), 0);
  // Noise only: the mean absolute change is about sd * sqrt(2 / pi).
  none.noise_sd = 4;
  cv::Mat diff;
  cv::absdiff(RenderView(s, k, kReference, none, 1), RenderGeometry(s, k, kReference), diff);
  EXPECT_NEAR(cv::mean(diff)[0], 4 * std::sqrt(2 / M_PI), 0.3);
}

// The servo loop's stream: one lighting per episode, fresh sensor noise per frame.
TEST(VsScene, VideoStreamKeepsTheLightAndRenewsTheNoise) {
  test::TempDir tmp;
  const PlanarScene s = MakePlanarScene(DotTexture(tmp, 320, 240), SceneKind::kMultiple, 1.0, kReference, 96);
  const CameraIntrinsics k;
  PhotometricOptions photo;
  photo.shadow_probability = 1;  // a shadow in every capture
  cv::Mat diff;
  cv::absdiff(RenderView(s, k, kReference, photo, 11, 1), RenderView(s, k, kReference, photo, 11, 2), diff);
  // Two independent N(0, 2) draws differ by 2 * 2 / sqrt(pi) = 2.26 grey levels on average.
  EXPECT_NEAR(cv::mean(diff)[0], 2 * photo.noise_sd / std::sqrt(M_PI), 0.4);
  PhotometricOptions quiet = photo;
  quiet.noise_sd = 0;
  EXPECT_EQ(cv::norm(RenderView(s, k, kReference, quiet, 11, 1), RenderView(s, k, kReference, quiet, 11, 2),
                     cv::NORM_INF), 0);  // the light holds
  EXPECT_GT(cv::norm(RenderView(s, k, kReference, quiet, 11, 1), RenderView(s, k, kReference, quiet, 12, 1),
                     cv::NORM_L1), 0);   // another episode, another light
}

TEST(VsScene, GlossyHighlightMovesWithTheCamera) {
  test::TempDir tmp;
  const PlanarScene s = MakePlanarScene(DotTexture(tmp, 320, 240), SceneKind::kGlossy, 1.0, kReference, 96);
  const CameraIntrinsics k;
  const PhotometricOptions photo = PhotometricOptions().WithoutVariation();
  auto brightest = [&](const Pose6& p) {
    cv::Mat grey, diff;
    cv::absdiff(RenderView(s, k, p, photo, 0), RenderGeometry(s, k, p), diff);
    cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
    cv::Point at;
    double peak;
    cv::minMaxLoc(grey, nullptr, &peak, nullptr, &at);
    EXPECT_GT(peak, 60);
    return at;
  };
  Pose6 moved = kReference;
  moved[0] += 0.10;
  const cv::Point a = brightest(kReference), b = brightest(moved);
  // In the image the highlight shifts by about (1 - 1.5 / 2.03) * 0.10 m * fx / z = 23 px.
  EXPECT_NEAR(cv::norm(a - b), 23, 6);
  PlanarScene matte = s;
  matte.kind = SceneKind::kBook;
  EXPECT_EQ(cv::norm(RenderView(matte, k, kReference, photo, 0), RenderGeometry(s, k, kReference), cv::NORM_INF), 0);
}

}  // namespace
}  // namespace graspvs
