// A killed run resumes and, with one thread, repeats the uninterrupted run's losses exactly.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include <torch/cuda.h>

#include "graspvs/common/error.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/config/config.h"
#include "graspvs/train/grasp_train.h"
#include "graspvs/train/run.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

// A tiny, fast run: 64 px inputs, a coarse crop grid, 2 epochs of 5 batches of 8.
std::vector<std::string> Tiny(const std::string& extra = "") {
  std::vector<std::string> s = {"data.root=" + test::SampleDir(), "crop.out_size=64",
                                "crop.stride=80", "train.batch_size=8", "train.epochs=2",
                                "train.checkpoint_every=2", "train.log_every=100", "seed=3"};
  if (!extra.empty()) s.push_back(extra);
  return s;
}

std::vector<double> Losses(const std::string& run) {
  std::vector<double> out;
  std::ifstream in(run + "/metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) break;  // a line being written right now
    if (j["kind"] == "step") {
      EXPECT_EQ(j["step"].get<size_t>(), out.size() + 1) << run;
      out.push_back(j["loss"].get<double>());
    }
  }
  return out;
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { InitThreads(1); }
};

// train.precision=bfloat16 too: the forward's bfloat16 kernels are as deterministic as float32's.
class ResumeIn : public Resume, public ::testing::WithParamInterface<const char*> {};

TEST_P(ResumeIn, StoppedRunContinuesWithIdenticalLosses) {
  test::TempDir t;
  const auto Tiny = [](const std::string& extra = "") {
    std::vector<std::string> s = graspvs::Tiny(extra);
    s.push_back(std::string("train.precision=") + GetParam());
    return s;
  };
  const nlohmann::json whole = TrainGrasp(Config::Load("", Tiny()), t / "whole");
  const std::vector<double> ref = Losses(t / "whole");
  ASSERT_GE(ref.size(), 8u);
  const int64_t per_epoch = static_cast<int64_t>(ref.size()) / 2;

  // Stop mid-epoch 1 (step 3), resume to the end.
  TrainGrasp(Config::Load("", Tiny("train.max_steps=3")), t / "split");
  EXPECT_EQ(Losses(t / "split").size(), 3u);
  EXPECT_EQ(ResumeGrasp(t / "split", {})["steps"], 3);  // at its train.max_steps already: no step
  EXPECT_EQ(Losses(t / "split").size(), 3u);
  const nlohmann::json resumed = ResumeGrasp(t / "split", {"train.max_steps=0"});
  EXPECT_EQ(resumed["steps"], whole["steps"]);
  const std::vector<double> got = Losses(t / "split");
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(got[i], ref[i]) << "step " << i + 1;
  EXPECT_EQ(resumed["val"], whole["val"]);
  EXPECT_GT(per_epoch, 3);
  EXPECT_TRUE(fs::exists(t / "split/checkpoints/best.pt"));
  EXPECT_TRUE(fs::exists(t / "split/loss.png"));
}

INSTANTIATE_TEST_SUITE_P(Precision, ResumeIn, ::testing::Values("float32", "bfloat16"));

// bfloat16 is not float32 under another name (autocast is on), yet it trains the same net: the
// first step's loss (the same weights and batch) within bfloat16's rounding of float32's.
TEST_F(Resume, BFloat16RoundsTheForwardOnly) {
  test::TempDir t;
  TrainGrasp(Config::Load("", Tiny("train.max_steps=1")), t / "f32");
  TrainGrasp(Config::Load("", Tiny("train.max_steps=1")).With({"train.precision=bfloat16"}), t / "bf16");
  const double f32 = Losses(t / "f32").at(0), bf16 = Losses(t / "bf16").at(0);
  EXPECT_NE(f32, bf16);
  EXPECT_NEAR(bf16, f32, 0.02 * f32);
}

// train.device: cpu is the default's run, loss for loss; cuda trains on a LibTorch that has a
// GPU and is refused, naming the key and writing nothing, on one without (Debian's).
TEST_F(Resume, TrainDevice) {
  test::TempDir t;
  TrainGrasp(Config::Load("", Tiny("train.max_steps=2")), t / "default");
  TrainGrasp(Config::Load("", Tiny("train.max_steps=2")).With({"train.device=cpu"}), t / "cpu");
  EXPECT_EQ(Losses(t / "cpu"), Losses(t / "default"));
  const Config cuda = Config::Load("", Tiny("train.max_steps=1")).With({"train.device=cuda"});
  if (torch::cuda::is_available()) {
    TrainGrasp(cuda, t / "cuda");
    EXPECT_NEAR(Losses(t / "cuda").at(0), Losses(t / "cpu").at(0), 1e-3 * Losses(t / "cpu").at(0));
    return;
  }
  try {
    TrainGrasp(cuda, t / "cuda");
    ADD_FAILURE() << "train.device=cuda trained on a LibTorch without CUDA";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--set train.device=cuda: train.device is cuda, but this LibTorch sees no CUDA device", 0), 0u) << e.what();
  }
  EXPECT_FALSE(fs::exists(t / "cuda"));
}

// optim.lr_schedule cosine: the rate is a function of the step alone, so a stopped run resumes
// with the same rates and losses; the log holds the rate each step used.
TEST_F(Resume, CosineScheduleResumesExactly) {
  test::TempDir t;
  TrainGrasp(Config::Load("", Tiny("optim.lr_schedule=cosine")), t / "whole");
  const std::vector<double> ref = Losses(t / "whole");
  std::vector<std::string> stopped = Tiny("optim.lr_schedule=cosine");
  stopped.push_back("train.max_steps=3");
  TrainGrasp(Config::Load("", stopped), t / "split");
  ResumeGrasp(t / "split", {"train.max_steps=0"});
  const std::vector<double> got = Losses(t / "split");
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(got[i], ref[i]) << "step " << i + 1;
  std::ifstream in(t / "whole/metrics.jsonl");
  const double total = static_cast<double>(ref.size()), lr = 0.002;
  int step = 0;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["kind"] != "step") continue;
    EXPECT_NEAR(j["lr"].get<double>(), lr * 0.5 * (1 + std::cos(M_PI * step / total)), 1e-12) << "step " << step + 1;
    ++step;
  }
  EXPECT_EQ(step, static_cast<int>(ref.size()));
  // Same first step as the constant rate (cos 0 = 1), then apart: the schedule is in force.
  TrainGrasp(Config::Load("", Tiny()), t / "constant");
  const std::vector<double> constant = Losses(t / "constant");
  EXPECT_EQ(constant[0], ref[0]);
  EXPECT_NE(constant.back(), ref.back());
}

TEST_F(Resume, SigkilledProcessResumes) {
  test::TempDir t;
  TrainGrasp(Config::Load("", Tiny()), t / "whole");
  const std::vector<double> ref = Losses(t / "whole");

  // The real thing: start the binary, kill -9 it once it has checkpointed, resume it.
  std::vector<std::string> args = {GRASPVS_BINARY, "--threads", "1", "train", "--out", t / "killed"};
  for (const auto& s : Tiny()) {
    args.push_back("--set");
    args.push_back(s);
  }
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (Losses(t / "killed").size() < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  ASSERT_TRUE(fs::exists(t / "killed/checkpoints/last.pt"));
  {  // The log reached the disk line by line: after kill -9 it shows how far the run got.
    std::ifstream log(t / "killed/train.log");
    const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("training: 2 epochs"), std::string::npos) << "train.log after kill -9: '" << text << "'";
  }

  const auto r = test::RunGraspvs("--threads 1 -q train --resume " + (t / "killed") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<double> got = Losses(t / "killed");
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(got[i], ref[i]) << "step " << i + 1;
}

TEST_F(Resume, RefusesToOverwriteARunAndCleansUpAFailedStart) {
  test::TempDir t;
  TrainGrasp(Config::Load("", Tiny("train.max_steps=1")), t / "run");
  EXPECT_THROW(TrainGrasp(Config::Load("", Tiny()), t / "run"), Error);
  // A dataset that does not exist: the error names it and no run folder is left behind.
  try {
    TrainGrasp(Config::Load("", Tiny("data.root=" + (t / "missing"))), t / "bad");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing: not a directory"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(t / "bad"));
  EXPECT_THROW(ResumeGrasp(t / "nothing", {}), Error);
  // In a folder that existed before: the failed start leaves it as it was (and empty here).
  fs::create_directories(t / "pre");
  EXPECT_THROW(TrainGrasp(Config::Load("", Tiny("data.root=" + (t / "missing"))), t / "pre"), Error);
  EXPECT_TRUE(fs::is_empty(t / "pre"));
  TrainGrasp(Config::Load("", Tiny("train.max_steps=1")), t / "pre");  // and the retry runs
  EXPECT_TRUE(fs::exists(t / "pre/checkpoints/last.pt"));
}

TEST_F(Resume, ARunKilledBeforeItsFirstCheckpointStartsOver) {
  test::TempDir t;
  // What a run killed while loading its data leaves: a log, the config, no checkpoint.
  t.Write("run/train.log", "[..] info: training run\n");
  t.Write("run/config.yaml", "seed: 3\n");
  fs::create_directories(t / "run/checkpoints");
  const nlohmann::json r = TrainGrasp(Config::Load("", Tiny("train.max_steps=2")), t / "run");
  EXPECT_EQ(r["steps"], 2);
  EXPECT_EQ(Losses(t / "run").size(), 2u);
  // A folder with a config.yaml but no train.log is not a graspvs run: left alone.
  t.Write("theirs/config.yaml", "mine: 1\n");
  EXPECT_THROW(TrainGrasp(Config::Load("", Tiny()), t / "theirs"), Error);
  EXPECT_TRUE(fs::exists(t / "theirs/config.yaml"));
}

TEST_F(Resume, TwoTrainersOnOneFolderAreRefused) {
  test::TempDir t;
  TrainGrasp(Config::Load("", Tiny("train.max_steps=1")), t / "run");
  const RunFolderLock held(t / "run");  // as another process training it would hold
  try {
    ResumeGrasp(t / "run", {});
    FAIL() << "resumed a folder another trainer holds";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is in use by another graspvs process"), std::string::npos) << e.what();
  }
  fs::create_directories(t / "fresh");
  const RunFolderLock fresh(t / "fresh");
  EXPECT_THROW(TrainGrasp(Config::Load("", Tiny()), t / "fresh"), Error);
  EXPECT_FALSE(fs::exists(t / "fresh/config.yaml"));
}

}  // namespace
}  // namespace graspvs
