// The trainer's standard hooks on a toy task (a 2-input linear model, scripted validation
// scores), so each file they write and each rate they set can be checked exactly.
#include "graspvs/train/hooks.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/train/checkpoint.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

class ToyTask : public TrainTask {
 public:
  ToyTask(int batches, std::vector<double> scores) : batches_(batches), scores_(std::move(scores)) {
    torch::manual_seed(0);
    model_ = torch::nn::Linear(2, 1);
  }
  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  int64_t BatchesPerEpoch() const override { return batches_; }
  void BeginEpoch(int, int64_t first_batch) override { next_ = first_batch; }
  bool NextLoss(torch::Tensor* loss, int* batch_size) override {
    if (next_++ >= batches_) return false;
    const torch::Tensor x = torch::ones({4, 2});
    *loss = (model_->forward(x) - 1).pow(2).mean();
    *batch_size = 4;
    return true;
  }
  nlohmann::json Validate() override {
    if (scores_.empty()) return {{"val_loss", nullptr}};  // as a task without a validation split
    const double s = scores_.at(std::min<size_t>(validated_++, scores_.size() - 1));
    return {{"val_loss", -s}, {"score", s}};
  }

 private:
  int batches_;
  std::vector<double> scores_;
  size_t validated_ = 0;
  int64_t next_ = 0;
  torch::nn::Linear model_{nullptr};
};

std::vector<nlohmann::json> Lines(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

int64_t SavedStep(const std::string& path) { return OpenCheckpoint(path).meta.step; }

TEST(Hooks, CheckpointsKeepTheBestScoreAndTheLastState) {
  test::TempDir dir;
  ToyTask task(3, {0.2, 0.5, 0.4});  // epoch 2 is the best
  torch::optim::SGD sgd(task.model()->parameters(), 0.01);
  Trainer t(task, sgd, 3, 0);
  t.AddHook(MakeCheckpointHook(dir.path(), "seed: 0\n", 0));
  t.Train();
  EXPECT_EQ(SavedStep(dir / "checkpoints/last.pt"), 9);
  EXPECT_EQ(SavedStep(dir / "checkpoints/best.pt"), 6);
  EXPECT_DOUBLE_EQ(OpenCheckpoint(dir / "checkpoints/best.pt").meta.best_score, 0.5);
  EXPECT_EQ(CheckpointConfig(dir / "checkpoints/last.pt"), "seed: 0\n");
}

TEST(Hooks, BestIsTheLastEpochWithoutValidationOrWhenSelectIsLast) {
  {
    test::TempDir dir;
    ToyTask task(3, {});  // no validation split: nothing to choose by
    torch::optim::SGD sgd(task.model()->parameters(), 0.01);
    Trainer t(task, sgd, 3, 0);
    t.AddHook(MakeMetricsHook(dir.path()));
    t.AddHook(MakeCheckpointHook(dir.path(), "", 0));
    t.AddHook(MakePlotHook(dir.path()));  // a null val_loss is no point on the plot (it threw)
    t.Train();
    EXPECT_EQ(SavedStep(dir / "checkpoints/best.pt"), 9);  // not epoch 1's weights
    EXPECT_FALSE(cv::imread(dir / "loss.png").empty());
  }
  test::TempDir dir;
  ToyTask task(3, {0.2, 0.5, 0.4});  // validation would pick epoch 2
  torch::optim::SGD sgd(task.model()->parameters(), 0.01);
  Trainer t(task, sgd, 3, 0);
  t.AddHook(MakeCheckpointHook(dir.path(), "", 0, "last"));
  t.Train();
  EXPECT_EQ(SavedStep(dir / "checkpoints/best.pt"), 9);
  EXPECT_DOUBLE_EQ(OpenCheckpoint(dir / "checkpoints/best.pt").meta.best_score, 0.5);  // still tracked
  EXPECT_EQ(test::Slurp(dir / "checkpoints/best.pt"), test::Slurp(dir / "checkpoints/last.pt"));
}

TEST(Hooks, AValidationScoreIsANumberUnderScore) {
  EXPECT_TRUE(HasValidationScore({{"val_loss", 0.1}, {"score", 0.5}}));
  EXPECT_FALSE(HasValidationScore({{"val_loss", nullptr}}));  // no validation split
  EXPECT_FALSE(HasValidationScore({{"score", nullptr}}));
  EXPECT_FALSE(HasValidationScore({{"score", "0.5"}}));
  EXPECT_FALSE(HasValidationScore(nullptr));
}

TEST(Hooks, CheckpointEveryStepsAndAtAnEarlyStop) {
  test::TempDir dir;
  ToyTask task(5, {0.1});
  torch::optim::SGD sgd(task.model()->parameters(), 0.01);
  Trainer t(task, sgd, 2, /*max_steps=*/7);  // stops in the middle of epoch 2
  t.AddHook(MakeCheckpointHook(dir.path(), "", /*every=*/2));
  t.Train();
  EXPECT_TRUE(t.state().stopped_early);
  EXPECT_EQ(SavedStep(dir / "checkpoints/last.pt"), 7);  // written at the stop
  EXPECT_EQ(SavedStep(dir / "checkpoints/best.pt"), 5);  // the only finished epoch
  CheckpointFile f = OpenCheckpoint(dir / "checkpoints/last.pt");
  EXPECT_EQ(f.meta.epoch, 1);
  EXPECT_EQ(f.meta.batch_in_epoch, 2);
}

TEST(Hooks, MetricsOneLinePerStepAndEpochAndResumeDropsTheRest) {
  test::TempDir dir;
  {
    ToyTask task(2, {0.3});
    torch::optim::SGD sgd(task.model()->parameters(), 0.01);
    Trainer t(task, sgd, 2, 0);
    t.AddHook(MakeMetricsHook(dir.path()));
    t.Train();
  }
  auto lines = Lines(dir / "metrics.jsonl");
  ASSERT_EQ(lines.size(), 6u);  // step 1, 2, epoch 0, step 3, 4, epoch 1
  EXPECT_EQ(lines[0]["kind"], "step");
  EXPECT_EQ(lines[0]["step"], 1);
  EXPECT_EQ(lines[0]["batch_size"], 4);
  EXPECT_EQ(lines[2]["kind"], "epoch");
  EXPECT_DOUBLE_EQ(lines[2]["val"]["score"].get<double>(), 0.3);
  EXPECT_EQ(lines[5]["step"], 4);
  // A resume from step 2 (as if killed after step 4): lines past step 2 go, the log goes on.
  std::ofstream(dir / "metrics.jsonl", std::ios::app) << "{\"kind\": \"step\", \"st";  // cut by a kill
  ToyTask task(2, {0.3});
  torch::optim::SGD sgd(task.model()->parameters(), 0.01);
  Trainer t(task, sgd, 2, 0);
  t.state().step = 2;
  t.state().epoch = 1;
  t.AddHook(MakeMetricsHook(dir.path()));
  t.Train();
  lines = Lines(dir / "metrics.jsonl");
  ASSERT_EQ(lines.size(), 6u);
  for (size_t i = 0; i + 1 < lines.size(); ++i)
    EXPECT_LE(lines[i]["step"].get<int>(), lines[i + 1]["step"].get<int>()) << "line " << i;
}

TEST(Hooks, CosineRatesFollowTheStepCount) {
  ToyTask task(4, {0.1});
  torch::optim::SGD sgd(task.model()->parameters(), 1.0);
  Trainer t(task, sgd, 2, 0);
  std::vector<double> seen;
  struct Recorder : Hook {
    std::vector<double>* seen;
    void AfterStep(Trainer& t) override { seen->push_back(t.optimizer().param_groups()[0].options().get_lr()); }
  };
  t.AddHook(MakeLrScheduleHook(0.002, "cosine"));
  auto r = std::make_unique<Recorder>();
  r->seen = &seen;
  t.AddHook(std::move(r));
  t.Train();
  ASSERT_EQ(seen.size(), 8u);
  for (int s = 1; s <= 8; ++s)  // after step s the rate for step s + 1 is set: from s / 8
    EXPECT_NEAR(seen[s - 1], 0.002 * 0.5 * (1 + std::cos(M_PI * s / 8.0)), 1e-12) << "step " << s;
  // constant leaves the optimiser's own rate.
  ToyTask task2(2, {0.1});
  torch::optim::SGD sgd2(task2.model()->parameters(), 0.5);
  Trainer t2(task2, sgd2, 1, 0);
  t2.AddHook(MakeLrScheduleHook(0.002, "constant"));
  t2.Train();
  EXPECT_DOUBLE_EQ(sgd2.param_groups()[0].options().get_lr(), 0.5);
}

TEST(Checkpoint, DamagedWeightBytesAreAnErrorNotAModel) {
  test::TempDir dir;
  torch::manual_seed(1);
  torch::nn::Linear net(64, 64);
  torch::optim::SGD sgd(net->parameters(), 0.01);
  SaveCheckpoint(dir / "c.pt", *net, sgd, TrainState{}, "seed: 0\n");
  torch::nn::Linear same(64, 64);
  LoadCheckpointWeights(dir / "c.pt", *same);  // intact: loads, the checksum agrees
  EXPECT_TRUE(torch::equal(same->weight, net->weight));
  // Flip one bit inside the stored weight bytes (found by their value in the file).
  std::ifstream in(dir / "c.pt", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const torch::Tensor w = net->weight.detach().contiguous();
  const std::string probe(static_cast<const char*>(w.data_ptr()), 32);
  const size_t at = bytes.find(probe);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 17] ^= 0x04;
  std::ofstream(dir / "c.pt", std::ios::binary) << bytes;
  torch::nn::Linear damaged(64, 64);
  try {
    LoadCheckpointWeights(dir / "c.pt", *damaged);
    FAIL() << "loaded damaged weights";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c.pt: damaged: its weights do not match their checksum"), std::string::npos)
        << e.what();
  }
}

TEST(Hooks, PlotDrawsTheLossCurve) {
  test::TempDir dir;
  ToyTask task(3, {0.2});
  torch::optim::SGD sgd(task.model()->parameters(), 0.01);
  Trainer t(task, sgd, 2, 0);
  t.AddHook(MakeMetricsHook(dir.path()));
  t.AddHook(MakePlotHook(dir.path()));
  t.Train();
  const cv::Mat png = cv::imread(dir / "loss.png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.size(), cv::Size(900, 500));
  for (const auto& e : fs::directory_iterator(dir.path()))  // no temporary file left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace graspvs
