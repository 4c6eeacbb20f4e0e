#include "graspvs/data/vs_make.h"

#include <gtest/gtest.h>

#include <filesystem>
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
  const PlanarScene scene = MakePlanarScene(sc.dir + "/" + sc.manifest.texture, sc.manifest.kind,
                                            sc.manifest.width_m, sc.manifest.reference, sc.manifest.background);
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
      {[](VsMakeOptions& m) { m.poses.count = {1, 1, 1}; }, "poses.low"},  // 3 views for 2 scenes
      {[](VsMakeOptions& m) { m.photo.noise_sd = -1; }, "photometric.noise_sd"},
  };
  for (const auto& [spoil, key] : bad) {
    VsMakeOptions m = o;
    spoil(m);
    EXPECT_EQ(m.Validate().rfind(key, 0), 0u) << key << ": " << m.Validate();
  }
}

}  // namespace
}  // namespace graspvs
