// model.hypotheses: a grasp CNN with K rectangles and a score each trains end to end, and every
// reader of its outputs answers with the top-scored rectangle.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/data/grasp_codec.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/train/grasp_train.h"
#include "test_util.h"

namespace graspvs {
namespace {

// K hypotheses assigned `assign` (winner | cell): 3 steps of training, then the fast path and the
// LibTorch module give the same K (6 + 1) outputs and answer with the top-scored rectangle.
// anchors: model.angle_anchors, K cells of `anchors` rectangles each; extra: more --set values.
void TrainAndAnswer(int cells, const std::string& assign, const std::string& model = "grasp_cnn", int side = 64,
                    int anchors = 1, const std::vector<std::string>& extra = {}) {
  const int K = cells * anchors;
  InitThreads(1);
  test::TempDir t;
  std::vector<std::string> sets = {
      "data.root=" + test::SampleDir(), "crop.out_size=" + std::to_string(side), "crop.stride=200",
      "train.batch_size=8", "model.name=" + model,
      "train.epochs=1", "train.max_steps=3", "train.log_every=100", "seed=4", "data.val_fraction=0.05",
      "data.train_fraction=0.8", "model.angle=sincos", "model.hypotheses=" + std::to_string(cells),
      "model.angle_anchors=" + std::to_string(anchors),
      "train.target=nearest", "train.hypothesis_assign=" + assign};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const Config cfg = Config::Load("", sets);
  const nlohmann::json trained = TrainGrasp(cfg, t / "run");
  EXPECT_EQ(trained.value("steps", 0), 3);
  std::vector<float> input(side * side * 3);
  for (size_t i = 0; i < input.size(); ++i) input[i] = static_cast<float>(i % 97) / 97.f - 0.5f;
  std::vector<std::vector<float>> raws;
  for (bool fast : {true, false}) {  // the fast path and the LibTorch module read the same head
    GraspPredictor p = GraspPredictor::FromCheckpoint(t / "run", fast);
    ASSERT_EQ(p.codec().hypotheses, K);
    EXPECT_EQ(p.codec().Outputs(), K * 7);
    std::vector<float> raw;
    const std::vector<GraspRect> rects = p.PredictInputs(input.data(), 1, &raw);
    ASSERT_EQ(raw.size(), static_cast<size_t>(K * 7));
    int best = 0;  // the scores are the last K outputs
    for (int k = 1; k < K; ++k)
      if (raw[6 * K + k] > raw[6 * K + best]) best = k;
    const GraspRect want = p.codec().Decode(raw.data() + 6 * best);
    EXPECT_DOUBLE_EQ(rects[0].x, want.x);
    EXPECT_DOUBLE_EQ(rects[0].y, want.y);
    EXPECT_DOUBLE_EQ(rects[0].theta, want.theta);
    raws.push_back(raw);
  }
  for (size_t i = 0; i < raws[0].size(); ++i) EXPECT_NEAR(raws[0][i], raws[1][i], 1e-4) << i;
}

TEST(Hypotheses, TrainEndToEndAndAnswerWithTheTopScoredRectangle) { TrainAndAnswer(3, "winner"); }

TEST(Hypotheses, TrainByCellEndToEndAndAnswerWithTheTopScoredRectangle) { TrainAndAnswer(4, "cell"); }

// grasp_fcn: at a 96 px input its trunk ends in 2 x 2 cells, so 4 hypotheses (LibTorch's forward
// on both paths: it has no fast engine).
TEST(Hypotheses, ConvolutionalCellsTrainEndToEndAndAnswerWithTheTopScoredRectangle) {
  TrainAndAnswer(4, "cell", "grasp_fcn", 96);
}

// The finer grid at 96 px: conv4's 4 x 4 map before the trunk's last pool, 16 hypotheses.
TEST(Hypotheses, FineConvolutionalCellsTrainEndToEndAndAnswerWithTheTopScoredRectangle) {
  TrainAndAnswer(16, "cell", "grasp_fcn", 96);
}

// Oriented anchors: 2 x 2 cells of 3 rectangles each, 12 in all, the top-scored one answers.
TEST(Hypotheses, AngleAnchoredCellsTrainEndToEndAndAnswerWithTheTopScoredRectangle) {
  TrainAndAnswer(4, "cell", "grasp_fcn", 96, 3);
}

// The same on conv4's 4 x 4 cells, each also answering for the grasps that cover its middle.
TEST(Hypotheses, CoveredAnchoredCellsTrainEndToEndAndAnswerWithTheTopScoredRectangle) {
  TrainAndAnswer(16, "cell", "grasp_fcn", 96, 3, {"train.hypothesis_cover=1"});
}

TEST(Hypotheses, ConvolutionalCellsOptionsValidate) {
  const auto error = [](std::vector<std::string> set) {
    set.push_back("model.name=grasp_fcn");
    return test::ErrorMessage([&] { ReadGraspConfig(Config::Load("", set)); });
  };
  EXPECT_EQ(error({"model.hypotheses=36", "train.hypothesis_assign=cell"}), "");
  EXPECT_EQ(error({"model.hypotheses=144", "train.hypothesis_assign=cell"}), "");
  EXPECT_EQ(error({"model.hypotheses=36", "model.angle_anchors=2", "train.hypothesis_assign=cell"}), "");
  EXPECT_NE(error({"model.hypotheses=36", "model.angle_anchors=0", "train.hypothesis_assign=cell"})
                .find("model.angle_anchors must be in [1, 8]"),
            std::string::npos);
  EXPECT_NE(error({"model.hypotheses=16", "train.hypothesis_assign=cell"})
                .find("model.hypotheses must be 36 or 144 for grasp_fcn (its 6 x 6 cells at crop.out_size 224, or "
                      "12 x 12 before the trunk's last pool), got 16"),
            std::string::npos);
  EXPECT_NE(error({"model.hypotheses=36"}).find("train.hypothesis_assign must be cell for grasp_fcn"), std::string::npos);
  EXPECT_NE(error({"crop.out_size=80", "model.hypotheses=1", "train.hypothesis_assign=cell"})
                .find("crop.out_size must be >= 96 for grasp_fcn (at least 2 x 2 cells), got 80"),
            std::string::npos);
}

TEST(Hypotheses, OptionsValidate) {
  const auto error = [](const std::string& set) {
    return test::ErrorMessage([&] { ReadGraspConfig(Config::Load("", {set})); });
  };
  EXPECT_EQ(error("model.hypotheses=0"), "--set model.hypotheses=0: model.hypotheses must be in [1, 16]");
  EXPECT_EQ(error("model.hypotheses=17"), "--set model.hypotheses=17: model.hypotheses must be in [1, 16]");
  EXPECT_EQ(error("train.hypothesis_relax=1"), "--set train.hypothesis_relax=1: train.hypothesis_relax must be in [0, 1)");
  EXPECT_EQ(error("model.hypotheses=4"), "");
  EXPECT_EQ(error("train.hypothesis_assign=grid"),
            "--set train.hypothesis_assign=grid: train.hypothesis_assign must be winner or cell");
  const std::string grid = test::ErrorMessage(
      [] { ReadGraspConfig(Config::Load("", {"model.hypotheses=8", "train.hypothesis_assign=cell"})); });
  EXPECT_NE(grid.find("train.hypothesis_assign cell needs model.hypotheses a square (4, 9 or 16), not 8"),
            std::string::npos) << grid;
  EXPECT_EQ(error("model.hypotheses=9"), "");
  EXPECT_EQ(error("train.hypothesis_score_quality=-1"),
            "--set train.hypothesis_score_quality=-1: train.hypothesis_score_quality must be in [0, 10] (0: a cell's "
            "score says whether it holds a grasp's centre)");
  const std::string quality = test::ErrorMessage(
      [] { ReadGraspConfig(Config::Load("", {"model.hypotheses=4", "train.hypothesis_score_quality=0.05"})); });
  EXPECT_NE(quality.find("train.hypothesis_score_quality needs train.hypothesis_assign cell"), std::string::npos)
      << quality;
  EXPECT_EQ(error("train.hypothesis_cover=-0.5"),
            "--set train.hypothesis_cover=-0.5: train.hypothesis_cover must be in [0, 4] (0: off; f: the share of a "
            "rectangle that covers cells)");
  const std::string cover = test::ErrorMessage(
      [] { ReadGraspConfig(Config::Load("", {"model.hypotheses=4", "train.hypothesis_cover=1"})); });
  EXPECT_NE(cover.find("train.hypothesis_cover needs train.hypothesis_assign cell"), std::string::npos) << cover;
}

}  // namespace
}  // namespace graspvs
