#include "graspvs/data/vs_make.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <opencv2/imgproc.hpp>
#include <set>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/data/vs_dataset.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

Config SmallMakeConfig(const test::TempDir& tmp) {
  cv::imwrite(tmp / "print.png", cv::Mat(300, 400, CV_8UC3, cv::Scalar(30, 90, 200)));
  tmp.Write("make.yaml",
            "scenes:\n"
            "  textures: [single:" + test::SampleDir() + "/pcd0100r.png, glossy:" + (tmp / "print.png") + "]\n"
            "poses: {high: 6, mid: 4, low: 5}\n");
  return Config::Load(tmp / "make.yaml");
}

TEST(VsMake, WritesWhatTheReaderReads) {
  test::TempDir tmp;
  const VsMakeOptions o = ReadVsMakeOptions(SmallMakeConfig(tmp));
  const nlohmann::json summary = MakeVsDataset(o, tmp / "vs");
  EXPECT_FALSE(fs::exists(tmp / "vs.partial"));
  EXPECT_TRUE(fs::exists(tmp / "vs/preview.png"));
  const VsDataset ds = LoadVsDataset(tmp / "vs");
  ASSERT_EQ(ds.scenes.size(), 2u);
  EXPECT_EQ(ds.scenes[0].name, "00_single_pcd0100r");
  EXPECT_EQ(ds.scenes[1].name, "01_glossy_print");
  // Counts spread over the scenes: high 3 + 3, mid 2 + 2, low 3 + 2.
  EXPECT_EQ(ds.scenes[0].Count(PoseSet::kHigh), 3);
  EXPECT_EQ(ds.scenes[0].Count(PoseSet::kLow), 3);
  EXPECT_EQ(ds.scenes[1].Count(PoseSet::kLow), 2);
  EXPECT_EQ(summary["pairs"].get<int64_t>(), PairCount(3, 2, 3) + PairCount(3, 2, 2));
  EXPECT_EQ(static_cast<int64_t>(BuildPairs(ds, 0).size()), summary["pairs"].get<int64_t>());
  const VsScene& sc = ds.scenes[0];
  ASSERT_TRUE(sc.has_manifest);
  EXPECT_EQ(sc.manifest.kind, SceneKind::kSingle);
  EXPECT_EQ(sc.manifest.camera.width, 640);
  // The Cornell photo's object box comes from its grasp labels, not the central half.
  EXPECT_NE(sc.manifest.object_box.width, 320);
  // Each view is what the manifest's scene looks like from its pose (up to the photometric part).
  const PlanarScene scene = ManifestScene(sc);
  for (int i : {0, 4, 7}) {
    const cv::Mat saved = cv::imread(sc.ImagePath(i));
    ASSERT_EQ(saved.size(), cv::Size(640, 360));
    cv::Mat diff;
    cv::absdiff(saved, RenderGeometry(scene, sc.manifest.camera, sc.views[i].pose), diff);
    cv::Mat bad = diff > 90;  // gains and shadows change levels; a wrong pose moves whole edges
    EXPECT_LT(cv::countNonZero(bad.reshape(1)), 0.02 * 640 * 360 * 3) << "view " << i;
    // Each pose lies within 6 standard deviations of the reference.
    const double sd = sc.views[i].set == PoseSet::kHigh ? 0.08 : sc.views[i].set == PoseSet::kMid ? 0.03 : 0.01;
    EXPECT_LT(std::abs(sc.views[i].pose[0] - 0.288), 6 * sd);
  }
}

TEST(VsMake, RefusesAndLeavesNothing) {
  test::TempDir tmp;
  const Config cfg = SmallMakeConfig(tmp);
  VsMakeOptions o = ReadVsMakeOptions(cfg);
  fs::create_directories(tmp / "full");
  tmp.Write("full/x.txt", "keep");
  EXPECT_THROW(MakeVsDataset(o, tmp / "full"), Error);
  EXPECT_TRUE(fs::exists(tmp / "full/x.txt"));
  o.scenes[1].path = tmp / "missing.png";
  EXPECT_THROW(MakeVsDataset(o, tmp / "out"), DataError);
  EXPECT_FALSE(fs::exists(tmp / "out"));
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  tmp.Write("bad.yaml", "scenes:\n  textures: [shiny:a.png]\n");
  try {
    ReadVsMakeOptions(Config::Load(tmp / "bad.yaml"));
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2: scenes.textures items: expected kind:path"), std::string::npos) << e.what();
  }
}

// Copies of each photo, varied: every scene's reference lies in the ranges and shows the whole
// object, the manifest describes the scene as rendered (turn included), and the varied photo
// still holds the object where its box says.
TEST(VsMake, VariedCopiesKeepTheObjectInView) {
  test::TempDir tmp;
  const Config cfg = SmallMakeConfig(tmp).With(
      {"scenes.copies=3", "scenes.vary_height_min=0.35", "scenes.vary_height_max=0.6", "scenes.vary_width_min=0.4",
       "scenes.vary_width_max=1.2", "scenes.vary_turn_deg=180", "scenes.vary_tilt_deg=4", "scenes.vary_crop=0.6",
       "scenes.vary_mirror=0.5", "scenes.vary_colour_sd=0.1", "scenes.vary_extra_object=1", "poses.high=12",
       "poses.mid=12", "poses.low=12"});
  const VsMakeOptions o = ReadVsMakeOptions(cfg);
  ASSERT_EQ(o.NumScenes(), 6);
  MakeVsDataset(o, tmp / "vs");
  const VsDataset ds = LoadVsDataset(tmp / "vs");
  ASSERT_EQ(ds.scenes.size(), 6u);
  EXPECT_EQ(ds.scenes[0].name, "00_single_pcd0100r_c0");
  EXPECT_EQ(ds.scenes[5].name, "05_glossy_print_c2");
  const cv::Mat photo = cv::imread(test::SampleDir() + "/pcd0100r.png");
  std::set<double> heights, widths, turns;
  for (const VsScene& sc : ds.scenes) {
    const VsSceneManifest& m = sc.manifest;
    EXPECT_GE(m.reference[2], 0.35);
    EXPECT_LE(m.reference[2], 0.6);
    EXPECT_GE(m.width_m, 0.4);
    EXPECT_LE(m.width_m, 1.2);
    heights.insert(m.reference[2]), widths.insert(m.width_m), turns.insert(m.turn_deg);
    const PlanarScene scene = ManifestScene(sc);
    EXPECT_GE(VisibleObjectFraction(scene, m.camera, m.reference), 0.999) << sc.name;
    for (const VsView& v : sc.views) EXPECT_GE(VisibleObjectFraction(scene, m.camera, v.pose), 0.6) << sc.name;
    for (int i : {0, static_cast<int>(sc.views.size()) - 1}) {  // the views are this scene's
      cv::Mat diff;
      cv::absdiff(cv::imread(sc.ImagePath(i)), RenderGeometry(scene, m.camera, sc.views[i].pose), diff);
      EXPECT_LT(cv::countNonZero(cv::Mat(diff > 90).reshape(1)), 0.02 * 640 * 360 * 3) << sc.name << " view " << i;
    }
    if (m.kind != SceneKind::kSingle) continue;
    // The target is the photo's object, up to the mirror and the colour cast.
    const cv::Mat texture = cv::imread(sc.dir + "/texture.png");
    const cv::Rect2d b = m.object_box;
    ASSERT_GE(b.x, 0);
    ASSERT_LE(b.x + b.width, texture.cols);
    const cv::Rect2d src = ObjectBox(test::SampleDir() + "/pcd0100r.png", SceneKind::kSingle, photo.size());
    EXPECT_NEAR(b.width, src.width, 1e-9);
    EXPECT_NEAR(b.height, src.height, 1e-9);
    cv::Mat a, c;
    cv::cvtColor(photo(cv::Rect(src)), a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(texture(cv::Rect(b)), c, cv::COLOR_BGR2GRAY);
    cv::Mat c_flipped, r, r_flipped;
    cv::flip(c, c_flipped, 1);
    cv::matchTemplate(a, c, r, cv::TM_CCOEFF_NORMED);  // same size: one correlation, blind to gains
    cv::matchTemplate(a, c_flipped, r_flipped, cv::TM_CCOEFF_NORMED);
    EXPECT_GT(std::max(r.at<float>(0, 0), r_flipped.at<float>(0, 0)), 0.95) << sc.name;
  }
  EXPECT_EQ(heights.size(), 6u);  // every copy its own
  EXPECT_EQ(widths.size(), 6u);
  EXPECT_EQ(turns.size(), 6u);
}

// Parts rendered in any order and assembled give MakeVsDataset's files, the summary's seconds
// apart; a part that did not run is named, and abandoning leaves nothing.
TEST(VsMake, PartsAssembleToTheSameDataset) {
  test::TempDir tmp;
  const VsMakeOptions o = ReadVsMakeOptions(SmallMakeConfig(tmp).With(
      {"scenes.copies=2", "scenes.vary_height_min=0.4", "scenes.vary_height_max=0.6", "scenes.vary_turn_deg=90",
       "scenes.vary_extra_object=1", "scenes.vary_relief_max=0.05"}));
  ASSERT_EQ(o.NumScenes(), 4);
  const nlohmann::json one = MakeVsDataset(o, tmp / "one");
  BeginVsDataset(o, tmp / "parts");
  RenderVsDatasetPart(o, tmp / "parts", 1, 3);
  std::vector<std::pair<int, int>> progress;
  RenderVsDatasetPart(o, tmp / "parts", 0, 3, [&](int done, int total) { progress.push_back({done, total}); });
  // Part 0 of 3 is scenes 0 and 3; part 1 (scene 1) had finished before it.
  EXPECT_EQ(progress, (std::vector<std::pair<int, int>>{{2, 4}, {3, 4}}));
  try {
    FinishVsDataset(o, tmp / "parts", 0);
    ADD_FAILURE() << "a missing part was not noticed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene 2 was not made by any part"), std::string::npos) << e.what();
  }
  RenderVsDatasetPart(o, tmp / "parts", 2, 3);
  nlohmann::json parts = FinishVsDataset(o, tmp / "parts", 0);
  EXPECT_FALSE(fs::exists(tmp / "parts.partial"));
  parts["root"] = one["root"];
  parts["seconds"] = one["seconds"];
  EXPECT_EQ(parts, one);
  auto a = test::FolderBytes(tmp / "one"), b = test::FolderBytes(tmp / "parts");
  ASSERT_EQ(a.size(), 4 * 3 + 15 + 2u);  // per scene texture, Labels, scene.yaml; 15 views; preview, summary
  a.erase("summary.json"), b.erase("summary.json");
  EXPECT_TRUE(a == b);
  EXPECT_THROW(RenderVsDatasetPart(o, tmp / "never", 0, 2), Error);  // not begun
  BeginVsDataset(o, tmp / "gone");
  RenderVsDatasetPart(o, tmp / "gone", 0, 2);
  AbandonVsDataset(tmp / "gone");
  EXPECT_FALSE(fs::exists(tmp / "gone.partial"));
  EXPECT_FALSE(fs::exists(tmp / "gone"));
}

// scenes.vary_shift moves the photo on the table, so the object sits off the reference view's
// centre (Table 8's desired view has it near the edge), and vary_reference_visible lets it be
// partly out of view; the scene on disk still renders as its views were rendered.
TEST(VsMake, ShiftedPhotosPutTheObjectOffCentre) {
  test::TempDir tmp;
  const std::vector<std::string> vary = {"scenes.copies=6", "scenes.vary_height_min=0.35",
                                         "scenes.vary_height_max=0.6", "poses.high=12", "poses.mid=12",
                                         "poses.low=12"};
  std::vector<std::string> shifted = vary;
  shifted.insert(shifted.end(), {"scenes.vary_shift=0.15", "scenes.vary_reference_visible=0.7"});
  MakeVsDataset(ReadVsMakeOptions(SmallMakeConfig(tmp).With(vary)), tmp / "plain");
  MakeVsDataset(ReadVsMakeOptions(SmallMakeConfig(tmp).With(shifted)), tmp / "shifted");
  const VsDataset plain = LoadVsDataset(tmp / "plain"), ds = LoadVsDataset(tmp / "shifted");
  ASSERT_EQ(ds.scenes.size(), 12u);
  // Where the object box's centre appears in the reference view.
  auto box_centre_px = [](const VsScene& sc) {
    const cv::Rect2d& b = sc.manifest.object_box;
    Eigen::Vector2d px;
    EXPECT_TRUE(Project(sc.manifest.camera, sc.manifest.reference,
                        ManifestScene(sc).TableAt(b.x + b.width / 2, b.y + b.height / 2), &px));
    return px;
  };
  double max_move_px = 0;
  int compared = 0;
  for (size_t s = 0; s < ds.scenes.size(); ++s) {
    const VsScene& sc = ds.scenes[s];
    const VsSceneManifest& m = sc.manifest;
    const PlanarScene scene = ManifestScene(sc);
    EXPECT_GE(VisibleObjectFraction(scene, m.camera, m.reference), 0.7) << sc.name;
    if (m.kind == SceneKind::kSingle) {  // (the glossy print's moving highlight can exceed the bound)
      const int last = static_cast<int>(sc.views.size()) - 1;
      cv::Mat diff;
      cv::absdiff(cv::imread(sc.ImagePath(last)), RenderGeometry(scene, m.camera, sc.views[last].pose), diff);
      EXPECT_LT(cv::countNonZero(cv::Mat(diff > 90).reshape(1)), 0.02 * 640 * 360 * 3) << sc.name;
    }
    // The added margin is bare table: the photo keeps its scale (scenes.width_m 1 m over its
    // own columns: 640 for the Cornell photo, 400 for the print).
    const int photo_cols = m.kind == SceneKind::kSingle ? 640 : 400;
    EXPECT_NEAR(m.width_m / cv::imread(sc.dir + "/texture.png").cols, 1.0 / photo_cols, 1e-9) << sc.name;
    // The shift is drawn last, so a scene drawn once in both datasets has the same reference:
    // its object moved by at most the shift (15 cm per axis) seen from the reference's height.
    if (plain.scenes[s].manifest.reference != m.reference) continue;
    ++compared;
    const double move_px = (box_centre_px(sc) - box_centre_px(plain.scenes[s])).norm();
    EXPECT_LE(move_px, std::sqrt(2.0) * 0.15 * m.camera.fx / (m.reference[2] - 0.01)) << sc.name;
    max_move_px = std::max(max_move_px, move_px);
  }
  EXPECT_GE(compared, 6);
  EXPECT_GT(max_move_px, 60);
}

TEST(VsMake, ReliefScenesKeepTheirHeightAndRenderAsSaved) {
  test::TempDir tmp;
  MakeVsDataset(ReadVsMakeOptions(SmallMakeConfig(tmp).With(
                    {"scenes.copies=4", "scenes.vary_relief_min=0.02", "scenes.vary_relief_max=0.1",
                     "scenes.vary_height_min=0.4", "scenes.vary_height_max=0.6", "poses.high=8", "poses.mid=8",
                     "poses.low=8"})),
                tmp / "relief");
  const VsDataset ds = LoadVsDataset(tmp / "relief");
  ASSERT_EQ(ds.scenes.size(), 8u);
  std::set<double> heights;
  for (const VsScene& sc : ds.scenes) {
    const VsSceneManifest& m = sc.manifest;
    EXPECT_GE(m.relief_m, 0.02) << sc.name;
    EXPECT_LE(m.relief_m, 0.1) << sc.name;
    heights.insert(m.relief_m);
    const PlanarScene scene = ManifestScene(sc);
    EXPECT_EQ(scene.relief_m, m.relief_m);
    EXPECT_GE(VisibleObjectFraction(scene, m.camera, m.reference), 0.999) << sc.name;
    if (m.kind != SceneKind::kSingle) continue;  // (the glossy highlight moves with the camera)
    for (int i : {0, static_cast<int>(sc.views.size()) - 1}) {  // the saved view is the relief's render
      cv::Mat diff;
      cv::absdiff(cv::imread(sc.ImagePath(i)), RenderGeometry(scene, m.camera, sc.views[i].pose), diff);
      EXPECT_LT(cv::countNonZero(cv::Mat(diff > 90).reshape(1)), 0.02 * 640 * 360 * 3) << sc.name;
    }
  }
  EXPECT_EQ(heights.size(), 8u);
  // A fixed height for every scene, and the manifest refuses one out of range.
  MakeVsDataset(ReadVsMakeOptions(SmallMakeConfig(tmp).With({"scenes.relief_m=0.05"})), tmp / "fixed");
  for (const VsScene& sc : LoadVsDataset(tmp / "fixed").scenes) EXPECT_EQ(sc.manifest.relief_m, 0.05) << sc.name;
  const std::string yaml = (LoadVsDataset(tmp / "fixed").scenes[0].dir) + "/scene.yaml";
  std::stringstream text;
  text << std::ifstream(yaml).rdbuf();
  std::string edited = text.str();
  ASSERT_NE(edited.find("relief_m: 0.05"), std::string::npos) << edited;
  edited.replace(edited.find("relief_m: 0.05"), 14, "relief_m: 0.5");
  std::ofstream(yaml) << edited;
  try {
    LoadVsDataset(tmp / "fixed");
    ADD_FAILURE() << "a relief of 0.5 m was read";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("scenes.relief_m"), std::string::npos) << e.what();
  }
}

TEST(VsMake, OrbitsTurnAboutWhatTheReferenceLooksAt) {
  test::TempDir tmp;
  const std::vector<std::string> keys = {"poses.high_sd=0 0 0 0 0 0", "poses.mid_sd=0 0 0 0 0 0",
                                         "poses.low_sd=0 0 0 0 0 0", "poses.high_orbit_deg=5"};
  MakeVsDataset(ReadVsMakeOptions(SmallMakeConfig(tmp).With(keys)), tmp / "vs");
  const VsDataset ds = LoadVsDataset(tmp / "vs");
  for (const VsScene& sc : ds.scenes) {
    const Pose6& ref = sc.manifest.reference;
    Eigen::Vector3d pivot;
    ASSERT_TRUE(ViewedTablePoint(ref, &pivot));
    double max_turn_deg = 0;
    for (const VsView& v : sc.views) {
      if (v.set != PoseSet::kHigh) {
        EXPECT_EQ(v.pose, ref) << sc.name << " view " << v.n;  // no sd, no orbit: the reference
        continue;
      }
      Eigen::Vector2d px;  // the viewed point stays at the principal point ...
      ASSERT_TRUE(Project(sc.manifest.camera, v.pose, pivot, &px));
      EXPECT_LT((px - Eigen::Vector2d(320, 180)).norm(), 1e-3) << sc.name << " view " << v.n;
      // ... while the camera moved and turned
      const Eigen::Isometry3d dHc = RelativePose(PoseToMatrix(ref), PoseToMatrix(v.pose));
      const double turn_deg = ThetaU(dHc.linear()).norm() * 180 / M_PI;
      // (to the precision of Labels.txt) at the reference's range from that point
      const double range = (PoseToMatrix(ref).translation() - pivot).norm();
      EXPECT_NEAR((PoseToMatrix(v.pose).translation() - pivot).norm(), range, 1e-5) << sc.name << " view " << v.n;
      EXPECT_NEAR(dHc.translation().norm(), 2 * range * std::sin(turn_deg * M_PI / 360),
                  2e-3 * dHc.translation().norm() + 1e-5)
          << sc.name << " view " << v.n;  // about the chord of the arc: it moved as far as it turned
      max_turn_deg = std::max(max_turn_deg, turn_deg);
    }
    EXPECT_GT(max_turn_deg, 2) << sc.name;
  }
}

TEST(VsMake, CountsSpreadOverScenes) {
  VsMakeOptions o;
  o.scenes.resize(3);
  o.poses.count = {10, 4, 2};
  EXPECT_EQ(o.SceneCounts(0), (std::array<int, 3>{4, 2, 1}));
  EXPECT_EQ(o.SceneCounts(1), (std::array<int, 3>{3, 1, 1}));
  EXPECT_EQ(o.SceneCounts(2), (std::array<int, 3>{3, 1, 0}));
  EXPECT_EQ(o.PlannedPairs(), PairCount(4, 2, 1) + PairCount(3, 1, 1) + PairCount(3, 1, 0));
}

TEST(VsMake, ValidateNamesTheKey) {
  VsMakeOptions o;
  EXPECT_EQ(o.Validate().rfind("scenes.textures", 0), 0u) << o.Validate();  // no photo
  o.scenes.resize(2);
  EXPECT_EQ(o.Validate(), "");
  const std::vector<std::pair<std::function<void(VsMakeOptions&)>, std::string>> bad = {
      {[](VsMakeOptions& m) { m.table.width_m = 0; }, "scenes.width_m"},
      {[](VsMakeOptions& m) { m.table.background = 256; }, "scenes.background"},
      {[](VsMakeOptions& m) { m.min_visible = 1.5; }, "scenes.min_visible"},
      {[](VsMakeOptions& m) { m.camera.fx = 0; }, "camera.fx"},
      {[](VsMakeOptions& m) { m.poses.count[1] = -1; }, "poses.mid"},
      {[](VsMakeOptions& m) { m.poses.sd[2][4] = -1; }, "poses.low_sd"},
      {[](VsMakeOptions& m) { m.poses.orbit_deg[0] = -1; }, "poses.high_orbit_deg"},
      {[](VsMakeOptions& m) { m.poses.orbit_deg[1] = 45; }, "poses.mid_orbit_deg"},
      {[](VsMakeOptions& m) { m.poses.count = {1, 1, 1}; }, "poses.low"},  // 3 views for 2 scenes
      {[](VsMakeOptions& m) { m.photo.noise_sd = -1; }, "photometric.noise_sd"},
      {[](VsMakeOptions& m) { m.vary.copies = 0; }, "scenes.copies"},
      {[](VsMakeOptions& m) { m.vary.copies = 2; }, "poses.low"},  // 6 views for 4 scenes
      {[](VsMakeOptions& m) { m.vary.height_max = 0.5; }, "scenes.vary_height_min"},
      {[](VsMakeOptions& m) { m.vary.width_min = 2, m.vary.width_max = 1; }, "scenes.vary_width_max"},
      {[](VsMakeOptions& m) { m.vary.crop = 0; }, "scenes.vary_crop"},
      {[](VsMakeOptions& m) { m.vary.turn_deg = 200; }, "scenes.vary_turn_deg"},
      {[](VsMakeOptions& m) { m.vary.shift_m = -0.1; }, "scenes.vary_shift"},
      {[](VsMakeOptions& m) { m.vary.reference_visible = 0; }, "scenes.vary_reference_visible"},
      {[](VsMakeOptions& m) { m.table.relief_m = -0.01; }, "scenes.relief_m"},
      {[](VsMakeOptions& m) { m.vary.relief_min = 0.1, m.vary.relief_max = 0.05; }, "scenes.vary_relief_max"},
      {[](VsMakeOptions& m) { m.table.relief_m = 0.25, m.poses.reference[2] = 0.3; }, "scenes.relief_m: the object's top"},
      {[](VsMakeOptions& m) { m.vary.relief_max = 0.2, m.vary.height_min = 0.25, m.vary.height_max = 0.5; },
       "scenes.vary_relief_max: the object's top"},
  };
  o.poses.count = {2, 2, 2};
  for (const auto& [spoil, key] : bad) {
    VsMakeOptions m = o;
    spoil(m);
    EXPECT_EQ(m.Validate().rfind(key, 0), 0u) << key << ": " << m.Validate();
  }
}

}  // namespace
}  // namespace graspvs
