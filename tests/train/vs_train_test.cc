// VS training end to end on a tiny rendered dataset: the run folder, exact resume, evaluation,
// and the errors a user meets first.
#include "graspvs/train/vs_train.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/eval/vs_eval.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/train/vs_loss.h"
#include <torch/torch.h>
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

class VsTrain : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    InitThreads(1);
    dir_ = new test::TempDir;
    cv::imwrite(*dir_ / "print.png", cv::imread(test::SampleDir() + "/pcd0110r.png"));
    const Config c = Config::Load("", {"scenes.textures=[single:" + test::SampleDir() + "/pcd0100r.png, book:" +
                                           (*dir_ / "print.png") + "]",
                                       "poses.high=10", "poses.mid=8", "poses.low=8"});
    MakeVsDataset(ReadVsMakeOptions(c), *dir_ / "vs");
  }
  static void TearDownTestSuite() { delete dir_; }

  // vs1 at 160x128, batches of 16: 2 epochs of 5 steps (Adam lr 0.001: the VS defaults).
  static std::vector<std::string> Tiny(const std::string& extra = "") {
    std::vector<std::string> s = {"data.root=" + (*dir_ / "vs"), "model.name=vs1", "model.width=160",
                                  "model.height=128",
                                  "train.batch_size=16", "train.epochs=2", "train.checkpoint_every=2",
                                  "train.log_every=100", "seed=5"};
    if (!extra.empty()) s.push_back(extra);
    return s;
  }
  static std::vector<std::string> With(std::vector<std::string> sets, const std::string& extra) {
    sets.push_back(extra);
    return sets;
  }
  static std::vector<double> Losses(const std::string& run) {
    std::vector<double> out;
    std::ifstream in(run + "/metrics.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      if (j["kind"] == "step") out.push_back(j["loss"].get<double>());
    }
    return out;
  }
  static test::TempDir* dir_;
};
test::TempDir* VsTrain::dir_ = nullptr;

TEST_F(VsTrain, TrainsResumesAndEvaluates) {
  test::TempDir t;
  const nlohmann::json whole = TrainVs(Config::Load("", Tiny()), t / "whole");
  // 2 scenes x (5*4 + 4*4 + C(4,2) + C(4,2)) = 96 pairs; 80 % = 77 train pairs: 5 batches of 16.
  EXPECT_EQ(whole["steps"], 10);
  for (const std::string f : {"config.yaml", "splits.json", "metrics.jsonl", "train.log", "loss.png",
                        "checkpoints/last.pt", "checkpoints/best.pt"})
    EXPECT_TRUE(fs::exists(t / "whole/" + f)) << f;
  const std::vector<double> ref = Losses(t / "whole");
  ASSERT_EQ(ref.size(), 10u);
  for (double l : ref) EXPECT_TRUE(std::isfinite(l) && l > 0);
  EXPECT_TRUE(whole["val"]["val_loss"].is_number());

  TrainVs(Config::Load("", Tiny("train.max_steps=3")), t / "split");
  const nlohmann::json resumed = ResumeVs(t / "split", {"train.max_steps=0"});
  EXPECT_EQ(resumed["steps"], 10);
  const std::vector<double> got = Losses(t / "split");
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(got[i], ref[i]) << "step " << i + 1;
  EXPECT_EQ(resumed["val"], whole["val"]);

  const Config cfg = Config::Load(t / "whole/config.yaml");
  const nlohmann::json r = EvaluateVs(cfg, t / "whole", t / "eval");
  EXPECT_EQ(r["pairs"], 5);  // 5 % of 96
  EXPECT_EQ(r["model"], "vs1");
  EXPECT_GT(r["mse"].get<double>(), 0);
  EXPECT_NEAR(r["mse_sum"].get<double>(), 6 * r["mse"].get<double>(), 1e-9);
  EXPECT_GT(r["zero_velocity_mse"].get<double>(), 0);
  EXPECT_GT(r["fps"].get<double>(), 0);
  EXPECT_TRUE(fs::exists(t / "eval/vs_scatter.png"));
  int64_t band_pairs = 0;
  double band_sq = 0;
  for (const auto& b : r["by_label_norm"]) {
    band_pairs += b["pairs"].get<int64_t>();
    band_sq += b["mse"].get<double>() * b["pairs"].get<int64_t>();
  }
  EXPECT_EQ(band_pairs, 5);
  EXPECT_NEAR(band_sq / 5, r["mse"].get<double>(), 1e-9);  // the bands partition the test pairs
  EXPECT_TRUE(fs::exists(t / "eval/vs_eval.json"));

  // The checkpoint as a predictor: SI units, the same numbers on the fast and the plain path.
  VsPredictor fast = VsPredictor::FromCheckpoint(t / "whole"), plain = VsPredictor::FromCheckpoint(t / "whole", false);
  EXPECT_EQ(fast.options().width, 160);
  const VsDataset ds = LoadVsDataset(*dir_ / "vs");
  const cv::Mat d = cv::imread(ds.scenes[0].ImagePath(12)), c = cv::imread(ds.scenes[0].ImagePath(0));
  const auto a = fast.Predict(d, c), b = plain.Predict(d, c);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(a[i], b[i], 1e-4 + 1e-3 * std::abs(b[i]));
  // Given where a grasp CNN belongs (predict, eval's grasp scores, --grasp-checkpoint): the error
  // says what it is and which commands take it.
  try {
    GraspPredictor::FromCheckpoint(t / "whole");
    ADD_FAILURE() << "a VS checkpoint loaded as a grasp CNN";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("a vs1 checkpoint (a visual-servoing model), not a grasp CNN's: give it to "
                                         "servo or grasp-bench as --vs-checkpoint"),
              std::string::npos)
        << e.what();
  }
}

TEST(VsLoss, MseAndRelativeByHand) {
  // Two pairs: a large displacement missed by 1 and a small one missed by 1.
  const torch::Tensor label = torch::tensor({8.0f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.4f, 0.f, 0.f, 0.f, 0.3f}).view({2, 6});
  const torch::Tensor pred = label + torch::tensor({1.0f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 1.0f}).view({2, 6});
  EXPECT_NEAR(VsLoss(pred, label, "mse", 0.3).item<double>(), 2.0 / 12, 1e-6);
  // relative: (1 / (64 + 0.09) + 1 / (0.16 + 0.09 + 0.09)) / 2: the small pair's miss dominates.
  EXPECT_NEAR(VsLoss(pred, label, "relative", 0.3).item<double>(), (1 / 64.09 + 1 / 0.34) / 2, 1e-5);
  EXPECT_THROW(VsLoss(pred, label, "huber", 0.3), OptionError);
}

TEST_F(VsTrain, ScoreBandsByLabelSize) {
  const VsDataset ds = LoadVsDataset(*dir_ / "vs");
  const std::vector<VsPair> pairs = BuildPairs(ds, 1);
  const VsViewCache cache(ds, 160, 128);
  const std::array<double, 2> scale{100, 57.29577951308232};
  // A forward that answers each pair's label times `gain`.
  auto score = [&](double gain) {
    int64_t next = 0;
    const VsForward forward = [&](const VsBatch& b) {
      std::vector<std::array<double, 6>> out;
      for (int i = 0; i < b.size; ++i) {
        auto l = PairLabel(ds, pairs[next++]);
        for (double& x : l) x *= gain;
        out.push_back(l);
      }
      return out;
    };
    return ScoreVsPairs(forward, ds, cache, pairs, scale, 0, 16);
  };
  const VsScore right = score(1), wrong = score(-1);
  int64_t n = 0;
  for (int b = 0; b < 3; ++b) {
    n += right.bands[b].n;
    EXPECT_EQ(right.bands[b].right_way, right.bands[b].n);
    EXPECT_NEAR(right.bands[b].cosine, right.bands[b].n, 1e-9);
    EXPECT_EQ(wrong.bands[b].right_way, 0);
    EXPECT_NEAR(wrong.bands[b].cosine, -wrong.bands[b].n, 1e-9);
    // Answering -label misses by 2 label: 4 times the zero-velocity error.
    EXPECT_NEAR(wrong.bands[b].sq_err, 4 * wrong.bands[b].sq_label, 1e-6 * (1 + wrong.bands[b].sq_label));
  }
  EXPECT_EQ(n, static_cast<int64_t>(pairs.size()));
  EXPECT_GT(right.bands[2].n, 0);  // the High pairs (80 mm SD) are above 3
  EXPECT_NEAR(right.mse(), 0, 1e-12);
}

TEST_F(VsTrain, RelativeLossTrains) {
  test::TempDir t;
  TrainVs(Config::Load("", Tiny("train.loss=relative")), t / "rel");
  const std::vector<double> rel = Losses(t / "rel");
  ASSERT_EQ(rel.size(), 10u);
  // Each pair's term is |pred - label|^2 / (|label|^2 + floor^2): an untrained network's
  // near-zero outputs give terms near 1; no pair weighs more than 1 / floor^2 per unit error.
  for (double l : rel) {
    EXPECT_TRUE(std::isfinite(l));
    EXPECT_GT(l, 0.1);
    EXPECT_LT(l, 20.0);
  }
  TrainVs(Config::Load("", Tiny()), t / "mse");
  const std::vector<double> mse = Losses(t / "mse");
  ASSERT_EQ(mse.size(), rel.size());
  EXPECT_NE(rel[0], mse[0]);  // the same first batch and weights, another loss
}

// train.init: a new run that starts from another run's weights (an on-policy round fine-tunes the
// previous round's model). Its first loss is that model's on the first batch, not a fresh one's.
TEST_F(VsTrain, FineTuneStartsFromAnotherRunsWeights) {
  test::TempDir t;
  TrainVs(Config::Load("", Tiny()), t / "a");
  TrainVs(Config::Load("", Tiny("train.init=" + (t / "a"))), t / "b");
  TrainVs(Config::Load("", Tiny("train.init=" + (t / "a/checkpoints/best.pt"))), t / "c");
  const std::vector<double> a = Losses(t / "a"), b = Losses(t / "b"), c = Losses(t / "c");
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(b[0], c[0]);  // a run folder means its best.pt
  EXPECT_NE(b[0], a[0]);  // the same batch and seed, other weights
  // The model it loads must be the same network.
  std::vector<std::string> other = Tiny("train.init=" + (t / "a"));
  other.push_back("model.name=vs2");
  try {
    TrainVs(Config::Load("", other), t / "d");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(t / "a/checkpoints/best.pt"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(t / "d"));
}

// augment.* on the pairs: the draws are the (seed, epoch, pair)'s, so a resumed run gives the
// same losses; and they change what the network sees (other losses than without).
TEST_F(VsTrain, AugmentedPairsResumeExactly) {
  test::TempDir t;
  auto augmented = [&](std::vector<std::string> s) {
    for (const std::string x : {"augment.flip=true", "augment.channel_shuffle=true", "augment.invert=0.3",
                                "augment.contrast=0.2"})
      s.push_back(x);
    return s;
  };
  TrainVs(Config::Load("", augmented(Tiny())), t / "whole");
  TrainVs(Config::Load("", augmented(Tiny("train.max_steps=3"))), t / "split");
  ResumeVs(t / "split", {"train.max_steps=0"});
  TrainVs(Config::Load("", Tiny()), t / "plain");
  const std::vector<double> ref = Losses(t / "whole"), got = Losses(t / "split"), plain = Losses(t / "plain");
  ASSERT_EQ(ref.size(), 10u);
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(got[i], ref[i]) << "step " << i + 1;
  EXPECT_NE(plain[0], ref[0]);  // the same weights and batch order: only the inputs differ
}

TEST_F(VsTrain, MeaningfulErrors) {
  test::TempDir t;
  auto message = [&](const std::vector<std::string>& sets) -> std::string {
    try {
      TrainVs(Config::Load("", sets), t / "bad");
    } catch (const Error& e) {
      EXPECT_FALSE(fs::exists(t / "bad")) << "a failed start leaves no run folder";
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message(Tiny("data.split=iw")).find("data.split must be pairs or scenes"), std::string::npos);
  EXPECT_NE(message(Tiny("model.width=40")).find("model.width must be >="), std::string::npos);
  EXPECT_NE(message(Tiny("train.loss=huber")).find("train.loss must be mse or relative, got 'huber'"),
            std::string::npos);
  EXPECT_NE(message(Tiny("train.loss_floor=0")).find("train.loss_floor must be > 0"), std::string::npos);
  EXPECT_NE(message(Tiny("augment.rotation_deg=90")).find("augment.rotation_deg must be 0 for a VS model"),
            std::string::npos);
  EXPECT_NE(message(Tiny("augment.scale_max=1.2")).find("augment.scale_min and augment.scale_max must be 1"),
            std::string::npos);
  EXPECT_NE(message(With(Tiny("model.name=vs2"), "model.fine_grid=true")).find("model.fine_grid is for vs1 only"),
            std::string::npos);
  EXPECT_NE(message(Tiny("augment.invert=2")).find("augment.invert must be in [0, 1]"), std::string::npos);
  EXPECT_NE(message(Tiny("data.root=" + (t / "none"))).find("none: not a folder"), std::string::npos);
  // A grasp checkpoint is not a VS predictor.
  EXPECT_THROW(VsPredictor::FromCheckpoint(t / "nothing"), Error);
  // Scenes split: 2 scenes cannot give a test and a validation scene and still train.
  EXPECT_NE(message(Tiny("data.split=scenes")).find("2 scenes cannot give 1 test and 1 validation"),
            std::string::npos);
}

}  // namespace
}  // namespace graspvs
