// Data-parallel training end to end (train/launch.h, train/data_parallel.h): `graspvs train
// --nproc N` against one process on the same global batch, resume across N, a killed rank, ranks
// that disagree. Runs the binary; each run is a few seconds on 64 px crops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

// 193 training crops (seed 3) in batches of 64: three full batches and one of a single crop, so a
// rank of two or three holds nothing of the last batch, and with three the slices are uneven
// (21, 21, 22): every padding path runs. optim.eps 0.01 and lr 0.0005: with the default 1e-7 Nadam's
// first steps are sign(gradient), so a gradient of float noise (a conv bias before batch norm)
// steps by the whole rate either way, and the runs part after two steps for rounding alone.
std::string Tiny(const std::string& extra = "") {
  return "--set data.root=" + test::SampleDir() +
         " --set crop.out_size=64 --set crop.stride=160 --set train.batch_size=64 --set train.epochs=2"
         " --set train.log_every=1 --set seed=3 --set optim.eps=0.01 --set optim.lr=0.0005 " + extra;
}

struct Step {
  double loss;
  int batch_size;
};

std::vector<Step> Steps(const std::string& run) {
  std::vector<Step> out;
  std::ifstream in(run + "/metrics.jsonl");
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["kind"] == "step") out.push_back({j["loss"].get<double>(), j["batch_size"].get<int>()});
  }
  return out;
}

// The first `n` losses of two runs agree to 1e-5 (relative, for a loss above 1). Beyond, float
// rounding grows as it does between one process on 1 and on 2 threads (docs/training.md, "Data-parallel training").
void ExpectSameLosses(const std::vector<Step>& a, const std::vector<Step>& b, size_t first, size_t n) {
  ASSERT_GE(a.size(), first + n);
  ASSERT_GE(b.size(), first + n);
  for (size_t i = first; i < first + n; ++i) {
    EXPECT_NEAR(a[i].loss, b[i].loss, 1e-5 * std::max(1.0, std::abs(a[i].loss))) << "step " << i + 1;
    EXPECT_EQ(a[i].batch_size, b[i].batch_size) << "step " << i + 1;
  }
}

TEST(DataParallel, TwoAndThreeProcessesTrainAsOneOnTheSameGlobalBatch) {
  test::TempDir t;
  const auto one = test::RunGraspvs("--threads 1 train " + Tiny() + " --out " + (t / "one"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const std::vector<Step> ref = Steps(t / "one");
  ASSERT_EQ(ref.size(), 8u);
  EXPECT_EQ(ref[3].batch_size, 1);  // the single-crop batch this test is built around
  for (int n : {2, 3}) {
    const std::string run = t / ("n" + std::to_string(n));
    const auto r = test::RunGraspvs("--threads 1 train --nproc " + std::to_string(n) + " " + Tiny() + " --out " + run + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<Step> s = Steps(run);
    ASSERT_EQ(s.size(), ref.size());
    ExpectSameLosses(ref, s, 0, 7);  // through the single-crop batch and three steps on its gradient
    // One answer and one writer for the world: a single JSON object, one log of the run.
    const auto j = nlohmann::json::parse(r.out);  // throws on two objects
    EXPECT_EQ(j["steps"], 8);
    EXPECT_EQ(j["run"], run);
    EXPECT_TRUE(fs::exists(run + "/checkpoints/best.pt"));
    EXPECT_NE(test::Slurp(run + "/train.log").find("data-parallel: rank 0 of " + std::to_string(n)), std::string::npos);
  }
}

// VS Model 1 too (its batch norms in both views' trunks, its dropout): 160 pairs in batches of
// 16, each split 5, 5 and 6 over three ranks (the first two pad one).
TEST(DataParallel, VsTrainingOnThreeProcessesIsOneProcess) {
  test::TempDir t;
  const std::string sample = test::SampleDir();
  const auto made = test::RunGraspvs("-q vs-dataset make --set 'scenes.textures=[single:" + sample + "/pcd0100r.png]' "
                                     "--set poses.high=10 --set poses.mid=8 --set poses.low=8 --out " + (t / "vs"));
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string vs = "--set data.root=" + (t / "vs") + " --set model.name=vs1 --set model.width=160"
                         " --set model.height=128 --set train.batch_size=16 --set train.epochs=2"
                         " --set train.log_every=1 --set seed=5 --set optim.eps=0.01";
  ASSERT_EQ(test::RunGraspvs("--threads 1 train " + vs + " --out " + (t / "one")).exit_code, 0);
  const auto three = test::RunGraspvs("--threads 1 train --nproc 3 " + vs + " --out " + (t / "three"));
  ASSERT_EQ(three.exit_code, 0) << three.err;
  const std::vector<Step> a = Steps(t / "one"), b = Steps(t / "three");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 6u);
  // Two steps to 1e-5; the third is 4.4e-5 apart on an AVX2 EPYC (6e-6 at step 4 with AVX-512):
  // rounding that depends on the CPU's kernels, as between 1 and 2 threads.
  ExpectSameLosses(a, b, 0, 2);
  EXPECT_NEAR(a[2].loss, b[2].loss, 1e-4 * std::abs(a[2].loss));
}

TEST(DataParallel, ResumesWithAnotherNumberOfProcesses) {
  test::TempDir t;
  ASSERT_EQ(test::RunGraspvs("--threads 1 train " + Tiny() + " --out " + (t / "whole")).exit_code, 0);
  const std::vector<Step> ref = Steps(t / "whole");
  // Two processes stop after 3 steps; one process resumes. And the other way round.
  const std::string a = t / "a", b = t / "b";
  auto r = test::RunGraspvs("--threads 1 train --nproc 2 " + Tiny("--set train.max_steps=3") + " --out " + a);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunGraspvs("--threads 1 train --resume " + a + " --set train.max_steps=0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunGraspvs("--threads 1 train " + Tiny("--set train.max_steps=3") + " --out " + b);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::RunGraspvs("--threads 1 train --nproc 2 --resume " + b + " --set train.max_steps=0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& run : {a, b}) {
    const std::vector<Step> s = Steps(run);
    ASSERT_EQ(s.size(), ref.size()) << run;
    ExpectSameLosses(ref, s, 0, 7);
  }
}

TEST(DataParallel, AKilledRankStopsTheOthersAndTheRunResumes) {
  test::TempDir t;
  const std::string run = t / "run";
  // A long run (200 epochs); rank 1 is killed once 3 steps are logged (a checkpoint every 2 steps).
  const std::string script =
      "{\n" + std::string(GRASPVS_BINARY) + " --threads 1 train --nproc 2 " +
      Tiny("--set train.epochs=200 --set train.checkpoint_every=2") + " --out " + run + " & L=$!\n" +
      "for i in $(seq 600); do [ \"$(grep -c '\"step\"' " + run + "/metrics.jsonl 2>/dev/null)\" -ge 3 ] 2>/dev/null && break; sleep 0.1; done\n"
      "for p in /proc/[0-9]*; do\n"
      "  if grep -q \"^PPid:[[:space:]]*$L$\" $p/status 2>/dev/null && tr '\\0' '\\n' < $p/environ | grep -qx RANK=1; then R1=${p#/proc/}; fi\n"
      "done\n"
      "[ -n \"$R1\" ] || { echo no rank 1; kill $L; exit 9; }\n"
      "kill -9 $R1; s=$(date +%s); wait $L; rc=$?; echo rc=$rc seconds=$(( $(date +%s) - s ))\n}";
  const auto r = test::RunCommand(script);
  ASSERT_NE(r.out.find("rc=1 "), std::string::npos) << r.out << r.err;
  const int seconds = std::stoi(r.out.substr(r.out.find("seconds=") + 8));
  EXPECT_LE(seconds, 15) << "the launcher waited for the others too long";  // 10 s grace at most
  EXPECT_NE(r.err.find("rank 1 was killed by signal 9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  // The run goes on from its last checkpoint, on one process, to the end of the epoch after next.
  const size_t logged = Steps(run).size();
  ASSERT_GE(logged, 3u);
  const size_t epochs = logged / 4 + 2;
  const auto again = test::RunGraspvs("--threads 1 train --resume " + run + " --set train.epochs=" + std::to_string(epochs));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(Steps(run).size(), 4 * epochs);
}

TEST(DataParallel, RanksWithDifferentConfigsAreRefusedBeforeAnythingIsWritten) {
  test::TempDir t;
  const std::string run = t / "run";
  const std::string env = "MASTER_ADDR=127.0.0.1 MASTER_PORT=$((20000 + $$ % 20000)) WORLD_SIZE=2";
  const std::string script =
      "{\n" + env + " RANK=0 " + GRASPVS_BINARY + " --threads 1 train " + Tiny() + " --out " + run + " 2>" + (t / "e0") + " & A=$!\n" +
      env + " RANK=1 " + GRASPVS_BINARY + " --threads 1 train " + Tiny("--set optim.lr=0.01") + " --out " + run + " 2>" + (t / "e1") + "; B=$?\n" +
      "wait $A; echo rc=$?,$B\n}";
  const auto r = test::RunCommand(script);
  EXPECT_NE(r.out.find("rc=1,1"), std::string::npos) << r.out;
  const std::string e0 = test::Slurp(t / "e0"), e1 = test::Slurp(t / "e1");
  EXPECT_NE(e0.find("rank 1's config differs from rank 0's"), std::string::npos) << e0;
  EXPECT_NE(e1.find("lr: 0.01"), std::string::npos) << e1;  // the line that differs
  EXPECT_FALSE(fs::exists(run));
  // A world without RANK, and --nproc inside a world: one clear message each.
  auto bad = test::RunCommand("WORLD_SIZE=2 " + std::string(GRASPVS_BINARY) + " train " + Tiny() + " --out " + run);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("RANK is not set"), std::string::npos) << bad.err;
  bad = test::RunGraspvs("train --nproc 0 " + Tiny() + " --out " + run);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_FALSE(fs::exists(run));
}

}  // namespace
}  // namespace graspvs
