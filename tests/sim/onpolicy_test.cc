#include "graspvs/sim/onpolicy.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/data/vs_batches.h"
#include "graspvs/data/vs_make.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

// A two-scene dataset whose scenes are varied copies (turned, other heights and widths).
VsDataset SmallDataset(const test::TempDir& tmp) {
  tmp.Write("make.yaml",
            "scenes:\n"
            "  textures: [single:" + test::SampleDir() + "/pcd0110r.png]\n"
            "  copies: 2\n  vary_height_min: 0.4\n  vary_height_max: 0.6\n  vary_width_min: 0.6\n"
            "  vary_width_max: 1.0\n  vary_turn_deg: 90\n"
            "poses: {high: 2, mid: 2, low: 2}\n");
  MakeVsDataset(ReadVsMakeOptions(Config::Load(tmp / "make.yaml")), tmp / "vs");
  return LoadVsDataset(tmp / "vs");
}

// The on-policy labeller against the label function: each episode's folder holds the states the
// controller visited (the loop re-run gives the same poses), the desired renders as its Low set,
// and every pair's label is the exact velocity from that state to the desired pose.
// A controller that creeps at half of PBVS: the loop visits states across the way in.
VsController HalfOfPbvs() {
  return [](const cv::Mat&, const cv::Mat&, const Eigen::Isometry3d& dHc) { return Twist(0.5 * VelocityLabel(dHc)); };
}

// Episodes over scenes: as many or more episodes than scenes cycle (the recipe's 192 over 192:
// episode e on scene e, as always); fewer are spread so that a dataset of 60 copies per photo,
// listed photo by photo, gives each photo its share.
TEST(OnPolicy, EpisodesCycleOrSpreadOverTheScenes) {
  for (int e = 0; e < 192; ++e) EXPECT_EQ(EpisodeScene(e, 192, 192), static_cast<size_t>(e));
  EXPECT_EQ(EpisodeScene(5, 8, 3), 2u);  // 5 mod 3
  std::vector<int> per_photo(32, 0);
  for (int e = 0; e < 192; ++e) {
    const size_t s = EpisodeScene(e, 192, 1920);
    EXPECT_EQ(s, static_cast<size_t>(10 * e));
    ++per_photo.at(s / 60);
  }
  for (int n : per_photo) EXPECT_EQ(n, 6);
  EXPECT_EQ(EpisodeScene(2, 3, 10), 6u);  // floor(2 * 10 / 3)
}

TEST(OnPolicy, WritesTheVisitedStatesWithTheirExactLabels) {
  test::TempDir tmp;
  const VsDataset base = SmallDataset(tmp);
  SimConfig sim;
  sim.photo = PhotometricOptions();  // the capture's variation on
  OnPolicyOptions o;
  o.episodes = 3;
  o.max_iterations = 40;
  o.keep_every = 4;
  o.desired_views = 2;
  const VsController half = HalfOfPbvs();
  const nlohmann::json s = CollectOnPolicy(base, o, sim, half, tmp / "op1");
  EXPECT_FALSE(fs::exists(tmp / "op1.partial"));
  EXPECT_EQ(s["episodes"].get<int>(), 3);
  const VsDataset ds = LoadVsDataset(tmp / "op1");
  ASSERT_EQ(ds.scenes.size(), 3u);
  EXPECT_EQ(ds.scenes[0].name, "op1_e0000");
  int64_t pairs = 0;
  for (const VsScene& sc : ds.scenes) {
    const int visited = sc.Count(PoseSet::kHigh);
    ASSERT_EQ(sc.Count(PoseSet::kLow), 2);
    ASSERT_EQ(visited, 10);  // 40 iterations, every 4th
    pairs += PairCount(visited, 0, 2);
    // The scene is the base scene it ran on (turn, width and texture carried over).
    const VsScene& from = base.scenes[(&sc - &ds.scenes[0]) % base.scenes.size()];
    EXPECT_EQ(sc.manifest.turn_deg, from.manifest.turn_deg);
    EXPECT_EQ(sc.manifest.width_m, from.manifest.width_m);
    const Pose6 desired = sc.views[0].pose;
    EXPECT_EQ(sc.views[1].pose, desired);
    // The visited poses follow the loop: each step is the previous one moved by half the label.
    const Eigen::Isometry3d cdMo = PoseToMatrix(desired).inverse();
    double last_gap = 1e9;
    for (int i = 2; i < static_cast<int>(sc.views.size()); ++i) {
      const double gap = (cdMo * PoseToMatrix(sc.views[i].pose)).translation().norm();
      EXPECT_LT(gap, last_gap) << sc.name << " view " << i;  // approaching the goal
      last_gap = gap;
    }
    // The frame written is the scene from that pose (up to the capture's variation).
    const PlanarScene scene = ManifestScene(sc);
    cv::Mat diff;
    cv::absdiff(cv::imread(sc.ImagePath(5)), RenderGeometry(scene, sc.manifest.camera, sc.views[5].pose), diff);
    EXPECT_LT(cv::countNonZero(cv::Mat(diff > 90).reshape(1)), 0.02 * diff.total() * 3);
  }
  EXPECT_EQ(s["pairs"].get<int64_t>(), pairs);
  // OnPolicyBytes by hand: 3 textures and 3 x (2 + 40 / 4) views at the base's mean view size;
  // every episode here keeps all it may, so the estimate is near what was written.
  std::uintmax_t base_views = 0, base_bytes = 0, textures = 0, written = 0;
  for (const VsScene& sc : base.scenes)
    for (size_t v = 0; v < sc.views.size(); ++v, ++base_views) base_bytes += fs::file_size(sc.ImagePath(v));
  for (int e = 0; e < 3; ++e) textures += fs::file_size(base.scenes[e % 2].dir + "/" + base.scenes[e % 2].manifest.texture);
  EXPECT_EQ(OnPolicyBytes(base, o), textures + 3 * 12 * (base_bytes / base_views));
  for (const auto& f : fs::recursive_directory_iterator(tmp / "op1"))
    if (f.is_regular_file() && f.path().extension() == ".png") written += f.file_size();
  EXPECT_GT(OnPolicyBytes(base, o), 0.7 * written);
  EXPECT_LT(OnPolicyBytes(base, o), 1.3 * written);
  // Pairs: desired is a Low view, current a visited one; the label is the velocity to the goal.
  const std::vector<VsPair> built = BuildPairs(ds, 0);
  ASSERT_EQ(static_cast<int64_t>(built.size()), pairs);
  int checked = 0;
  for (const VsPair& p : built) {
    const VsScene& sc = ds.scenes[p.scene];
    if (sc.views[p.desired].set != PoseSet::kLow || sc.views[p.current].set != PoseSet::kHigh) continue;
    const Twist want = VelocityLabel(RelativePose(PoseToMatrix(sc.views[p.desired].pose),
                                                  PoseToMatrix(sc.views[p.current].pose)));
    const auto got = PairLabel(ds, p);
    for (int a = 0; a < 6; ++a) EXPECT_NEAR(got[a], want[a], 1e-12);
    EXPECT_GT(want.norm(), 1e-4);  // a state away from the goal, not the goal again
    ++checked;
  }
  EXPECT_EQ(checked, 3 * 10 * 2);
  // Deterministic: a second collection writes the same poses.
  CollectOnPolicy(base, o, sim, half, tmp / "op2");
  const VsDataset again = LoadVsDataset(tmp / "op2");
  for (size_t k = 0; k < ds.scenes.size(); ++k)
    for (size_t i = 0; i < ds.scenes[k].views.size(); ++i)
      EXPECT_EQ(ds.scenes[k].views[i].pose, again.scenes[k].views[i].pose);
}

// Episodes run in parts (any order) and assembled: CollectOnPolicy's files, summary.json's
// seconds apart; an episode no part ran is named.
TEST(OnPolicy, PartsAssembleToTheSameEpisodes) {
  test::TempDir tmp;
  const VsDataset base = SmallDataset(tmp);
  SimConfig sim;
  sim.photo = PhotometricOptions();
  OnPolicyOptions o;
  o.episodes = 3;
  o.max_iterations = 20;
  o.keep_every = 5;
  o.desired_views = 2;
  const VsController half = HalfOfPbvs();
  fs::create_directories(tmp / "a"), fs::create_directories(tmp / "b");
  const nlohmann::json one = CollectOnPolicy(base, o, sim, half, tmp / "a/op");
  BeginOnPolicy(base, o, tmp / "b/op");
  RunOnPolicyPart(base, o, sim, half, tmp / "b/op", 1, 2);
  EXPECT_NE(test::ErrorMessage([&] { FinishOnPolicy(base, o, tmp / "b/op", 0); }).find("episode 0 was not made"),
            std::string::npos);
  std::vector<int> progress;
  RunOnPolicyPart(base, o, sim, half, tmp / "b/op", 0, 2, [&](int done, int) { progress.push_back(done); });
  EXPECT_EQ(progress, (std::vector<int>{2, 3}));
  nlohmann::json two = FinishOnPolicy(base, o, tmp / "b/op", one["seconds"]);
  EXPECT_FALSE(fs::exists(tmp / "b/op.partial"));
  two["root"] = one["root"];
  EXPECT_EQ(two, one);
  auto a = test::FolderBytes(tmp / "a/op"), b = test::FolderBytes(tmp / "b/op");
  ASSERT_EQ(a.size(), 3 * (3 + 2 + 4) + 1u);  // per episode texture, Labels, scene.yaml, 2 desired, 4 visited
  a.erase("summary.json"), b.erase("summary.json");
  EXPECT_TRUE(a == b);
  // summary.json's episodes are the same, in order.
  const nlohmann::json ja = ReadJsonFile(tmp / "a/op/summary.json"), jb = ReadJsonFile(tmp / "b/op/summary.json");
  EXPECT_EQ(ja["per_episode"], jb["per_episode"]);
  EXPECT_EQ(ja["per_episode"].size(), 3u);
}

TEST(OnPolicy, RefusesBadInputAndLeavesNothing) {
  test::TempDir tmp;
  const VsDataset base = SmallDataset(tmp);
  OnPolicyOptions o;
  o.episodes = 1;
  o.max_iterations = 5;
  const VsController failing = [](const cv::Mat&, const cv::Mat&, const Eigen::Isometry3d&) -> Twist {
    throw Error("the network gave NaN");
  };
  EXPECT_THROW(CollectOnPolicy(base, o, SimConfig(), failing, tmp / "out"), Error);
  EXPECT_FALSE(fs::exists(tmp / "out"));
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  fs::create_directories(tmp / "full");
  tmp.Write("full/x.txt", "keep");
  EXPECT_THROW(CollectOnPolicy(base, o, SimConfig(), failing, tmp / "full"), Error);
  EXPECT_TRUE(fs::exists(tmp / "full/x.txt"));
  // More episodes than the disk holds: refused before the first, nothing made.
  OnPolicyOptions huge = o;
  huge.episodes = 1000000, huge.max_iterations = 100000, huge.keep_every = 1;
  const std::string msg = test::ErrorMessage([&] { CollectOnPolicy(base, huge, SimConfig(), failing, tmp / "big"); });
  EXPECT_NE(msg.find(tmp / "big: the on-policy step (1000000 episodes) needs about "), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(tmp / "big.partial"));
  EXPECT_FALSE(fs::exists(tmp / "big"));
  o.keep_every = 0;
  EXPECT_EQ(o.Validate().rfind("onpolicy.keep_every", 0), 0u);
  tmp.Write("bad.yaml", "onpolicy:\n  start_sd: \"1 2 3\"\n");
  try {
    ReadOnPolicyOptions(Config::Load(tmp / "bad.yaml"));
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2: onpolicy.start_sd"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspvs
