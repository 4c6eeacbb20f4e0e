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

TEST(VsDataset, ManifestErrorsAreParseErrors) {
  // Found by fuzz_scene_yaml: a section that is not a map made yaml-cpp throw its own error
  // (exit 3, "internal error"); every malformed manifest is a ParseError naming the file.
  test::TempDir tmp;
  const std::string good =
      "texture: texture.png\nkind: single\nwidth_m: 1\nbackground: 96\nobject_box: [10, 10, 50, 40]\n"
      "camera: {width: 640, height: 360, fx: 460, fy: 460, cx: 320, cy: 180}\n"
      "reference: [0.288, 0.344, 0.532, 175.8, -5.5, 90]\n";
  tmp.Write("ok.yaml", good + "sets: {high: [0, 3], mid: [4, 5], low: [6, 7]}\n");
  EXPECT_EQ(ReadSceneManifest(tmp / "ok.yaml").mid.last, 5);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  for (const std::string& bad :
       {good + "sets:\n  3]\n", good + "sets: [1, 2]\n", good + "sets: {high: 5}\n", std::string("[1, 2]\n"),
        with("camera: {width: 640, height: 360, fx: 460, fy: 460, cx: 320, cy: 180}", "camera: 3"),
        with("width_m: 1", "width_m: -1"), with("object_box: [10, 10, 50, 40]", "object_box: [0, 0, 0, 5]"),
        with("reference: [0.288,", "reference: [1e300,")}) {
    tmp.Write("m.yaml", bad);
    EXPECT_THROW(ReadSceneManifest(tmp / "m.yaml"), ParseError) << bad;
  }
  // A key given twice was the first one's silently (yaml-cpp keeps it): now an error at the second.
  for (const auto& [bad, line] : {std::pair{good + "width_m: 2\n", 8}, {with("fx: 460, fy", "fx: 460, fx: 1, fy"), 6},
                                  {good + "sets: {high: [0, 3], high: [4, 5], low: [6, 7]}\n", 8}}) {
    tmp.Write("m.yaml", bad);
    try {
      ReadSceneManifest(tmp / "m.yaml");
      ADD_FAILURE() << bad;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("m.yaml:" + std::to_string(line) + ": '"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("is given twice"), std::string::npos) << e.what();
    }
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
