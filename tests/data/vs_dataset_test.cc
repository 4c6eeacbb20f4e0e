#include "graspvs/data/vs_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "graspvs/common/error.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

TEST(VsLabels, ReadsBothFormats) {
  test::TempDir tmp;
  tmp.Write("Labels.txt",
            "# comment\r\n"
            "3 0.1 0.2 0.5 180 -5 90\r\n"
            "\n"
            "(1, [0.3, 0.4, 0.6, 175.8, -5.5, 90.0])  # the authors' style\n"
            "(2,[0.31,0.41,0.61,176,-5,91])\n");
  const auto v = ReadVsLabels(tmp / "Labels.txt");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0].n, 1);  // sorted by n
  EXPECT_DOUBLE_EQ(v[0].pose[3], 175.8);
  EXPECT_EQ(v[1].n, 2);
  EXPECT_DOUBLE_EQ(v[1].pose[5], 91);
  EXPECT_EQ(v[2].n, 3);
  EXPECT_DOUBLE_EQ(v[2].pose[2], 0.5);
  // Written and read back: the same poses to the printed precision.
  WriteVsLabels(tmp / "out.txt", v);
  const auto w = ReadVsLabels(tmp / "out.txt");
  ASSERT_EQ(w.size(), 3u);
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 6; ++a) EXPECT_NEAR(w[i].pose[a], v[i].pose[a], 1e-8);
}

TEST(VsLabels, BadLinesNameFileAndLine) {
  test::TempDir tmp;
  const std::map<std::string, std::string> bad = {
      {"0 1 2 3 4 5 6\n1 0.1 0.2 x 1 2 3\n", ":2: 'x' is not a number"},
      {"0 1 2 3 4 5\n", ":1: expected 6 pose numbers"},
      {"0 1 2 3 4 5 6 7\n", ":1: unexpected '7'"},
      {"0 1 2 3 4 5 nan\n", ":1: pose value 'nan' is not finite"},
      {"0 1 2 3 4 5 6\n0 1 2 3 4 5 6\n", ":2: view 0 is listed twice"},
      {"a 1 2 3 4 5 6\n", ":1: expected 'n x y z alpha beta gamma'"}};
  for (const auto& [text, message] : bad) {
    tmp.Write("L.txt", text);
    try {
      ReadVsLabels(tmp / "L.txt");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(tmp / "L.txt" + message), std::string::npos) << e.what();
    }
  }
}

TEST(VsPairs, PaperCountFormula) {
  EXPECT_EQ(PairCount(0, 0, 0), 0);
  EXPECT_EQ(PairCount(3, 2, 4), 3 * 4 + 2 * 4 + 6 + 1);
  EXPECT_EQ(PairCount(0, 0, 0, 5), 10);
  // The paper-sized configuration (the defaults): 1,992 / 1,890 / 1,680 views over 20 scenes,
  // spread evenly (High 100 x 12 + 99 x 8, Mid 95 x 10 + 94 x 10, Low 84 each):
  // 84 * (1992 + 1890) + 20 * C(84,2) + 10 * C(95,2) + 10 * C(94,2).
  const VsMakeOptions o = ReadVsMakeOptions(Config::Defaults());
  EXPECT_EQ(o.scenes.size(), 20u);
  EXPECT_EQ(o.SceneCounts(0), (std::array<int, 3>{100, 95, 84}));
  EXPECT_EQ(o.SceneCounts(19), (std::array<int, 3>{99, 94, 84}));
  EXPECT_EQ(o.PlannedPairs(), 326088 + 69720 + 44650 + 43710);
}

VsDataset FakeDataset() {
  VsDataset ds;
  for (int s = 0; s < 3; ++s) {
    VsScene sc;
    sc.name = "s" + std::to_string(s);
    const int counts[3] = {4 + s, 3, 5};
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < counts[k]; ++i) {
        VsView v;
        v.n = static_cast<int>(sc.views.size());
        v.set = static_cast<PoseSet>(k);
        sc.views.push_back(v);
      }
    ds.scenes.push_back(sc);
  }
  VsScene loose;  // a real robot's folder without sets
  loose.name = "s3";
  for (int i = 0; i < 6; ++i) loose.views.push_back({i, {}, PoseSet::kAll});
  ds.scenes.push_back(loose);
  return ds;
}

TEST(VsPairs, BuilderFollowsTheDesiredRule) {
  const VsDataset ds = FakeDataset();
  const auto pairs = BuildPairs(ds, 7);
  int64_t expected = 0;
  for (int s = 0; s < 3; ++s) expected += PairCount(4 + s, 3, 5);
  expected += PairCount(0, 0, 0, 6);
  ASSERT_EQ(static_cast<int64_t>(pairs.size()), expected);
  std::set<std::tuple<int, int, int>> unique;
  int within_first = 0, within = 0;
  for (const VsPair& p : pairs) {
    ASSERT_NE(p.desired, p.current);
    const PoseSet d = ds.scenes[p.scene].views[p.desired].set, c = ds.scenes[p.scene].views[p.current].set;
    if (d != c) {
      EXPECT_EQ(d, PoseSet::kLow);  // across sets the Low view is the desired one
      EXPECT_NE(c, PoseSet::kLow);
    } else {
      EXPECT_NE(d, PoseSet::kHigh);  // no High x High pairs
      ++within;
      within_first += p.desired < p.current;
    }
    // Unordered uniqueness: no pair appears twice, in either order.
    EXPECT_TRUE(unique.insert({p.scene, std::min(p.desired, p.current), std::max(p.desired, p.current)}).second);
  }
  // The seeded coin shows both orders, roughly half each.
  EXPECT_GT(within_first, within / 4);
  EXPECT_LT(within_first, 3 * within / 4);
  const auto again = BuildPairs(ds, 7), other = BuildPairs(ds, 8);
  bool same = true, differ = false;
  for (size_t i = 0; i < pairs.size(); ++i) {
    same &= again[i].desired == pairs[i].desired;
    differ |= other[i].desired != pairs[i].desired;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differ);
}

TEST(VsPairs, SplitsByPairsAndByScenes) {
  const VsDataset ds = FakeDataset();
  const auto pairs = BuildPairs(ds, 0);
  VsSplitOptions o;
  const VsSplits p = SplitVsPairs(ds, pairs, o);
  const auto n = static_cast<double>(pairs.size());
  EXPECT_NEAR(p.train.size(), 0.80 * n, 1);
  EXPECT_NEAR(p.val.size(), 0.15 * n, 1);
  EXPECT_NEAR(p.test.size(), 0.05 * n, 1);
  EXPECT_EQ(p.train.size() + p.val.size() + p.test.size(), pairs.size());
  o.mode = VsSplitMode::kScenes;
  o.val = 0.25;
  o.test = 0.25;
  const VsSplits s = SplitVsPairs(ds, pairs, o);
  ASSERT_EQ(s.test_scenes.size(), 1u);
  ASSERT_EQ(s.val_scenes.size(), 1u);
  EXPECT_NE(s.test_scenes[0], s.val_scenes[0]);
  for (const VsPair& q : s.test) EXPECT_EQ(ds.scenes[q.scene].name, s.test_scenes[0]);
  for (const VsPair& q : s.val) EXPECT_EQ(ds.scenes[q.scene].name, s.val_scenes[0]);
  for (const VsPair& q : s.train) {
    EXPECT_NE(ds.scenes[q.scene].name, s.test_scenes[0]);
    EXPECT_NE(ds.scenes[q.scene].name, s.val_scenes[0]);
  }
  EXPECT_EQ(s.train.size() + s.val.size() + s.test.size(), pairs.size());
  o.val = o.test = 0.5;
  EXPECT_THROW(SplitVsPairs(ds, pairs, o), OptionError);  // nothing left to train on
}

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

TEST(VsDataset, ReaderErrors) {
  test::TempDir tmp;
  EXPECT_THROW(LoadVsDataset(tmp / "nope"), DataError);
  EXPECT_THROW(LoadVsDataset(tmp.path()), DataError);  // no scene folder
  fs::create_directories(tmp / "a");
  tmp.Write("a/Labels.txt", "0 0.3 0.3 0.5 180 0 90\n");
  try {
    LoadVsDataset(tmp.path());
    ADD_FAILURE();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("a/0.png: listed in Labels.txt but missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspvs
