// train.ensemble: N models in one run folder, trained with seeds seed + k on one split, and
// read back as one predictor that averages their raw outputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/models/checkpoint.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/train/grasp_train.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

Config Tiny(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> s = {"data.root=" + test::SampleDir(), "crop.out_size=64", "crop.stride=200",
                                "train.batch_size=8", "train.epochs=1", "train.max_steps=2",
                                "train.log_every=100", "seed=7"};
  s.insert(s.end(), extra.begin(), extra.end());
  return Config::Load("", s);
}

// Raw outputs of `p` for two fixed random inputs.
std::vector<float> Raw(GraspPredictor& p) {
  const int side = p.crop().out_size;
  std::vector<float> in(2 * side * side * 3);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  for (float& v : in) v = u(rng);
  std::vector<float> raw;
  p.PredictInputs(in.data(), 2, &raw);
  return raw;
}

class Ensemble : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { InitThreads(1); }
};

TEST_F(Ensemble, TrainsMembersWithTheirSeedsOnOneSplitAndAveragesThem) {
  test::TempDir t;
  const nlohmann::json r = TrainGrasp(Tiny({"train.ensemble=2"}), t / "run");
  ASSERT_EQ(r["members"].size(), 2u);
  EXPECT_EQ(r["steps"], 4);
  EXPECT_EQ(EnsembleMembers(t / "run"), (std::vector<std::string>{t / "run/member_0", t / "run/member_1"}));
  // Each member: its own seed, the folder's split, one model.
  for (int k = 0; k < 2; ++k) {
    const std::string m = t / ("run/member_" + std::to_string(k));
    const Config c = Config::Load(m + "/config.yaml");
    EXPECT_EQ(c.Get<int>("seed"), 7 + k);
    EXPECT_EQ(c.Get<int>("train.ensemble"), 1);
    EXPECT_EQ(ReadJsonFile(m + "/splits.json"), ReadJsonFile(t / "run/splits.json"));
  }
  // The folder is read as the mean of the members' raw outputs; the members differ.
  GraspPredictor a = GraspPredictor::FromCheckpoint(t / "run/member_0");
  GraspPredictor b = GraspPredictor::FromCheckpoint(t / "run/member_1");
  GraspPredictor e = GraspPredictor::FromCheckpoint(t / "run");
  EXPECT_EQ(a.members(), 1);
  EXPECT_EQ(e.members(), 2);
  EXPECT_EQ(e.parameters(), a.parameters() + b.parameters());
  const std::vector<float> ra = Raw(a), rb = Raw(b), re = Raw(e);
  ASSERT_EQ(re.size(), ra.size());
  EXPECT_NE(ra, rb);
  for (size_t i = 0; i < re.size(); ++i) EXPECT_NEAR(re[i], (ra[i] + rb[i]) / 2, 1e-5) << i;
  // Where one model is needed (export), the folder is a clear error naming a member.
  try {
    ResolveCheckpoint(t / "run");
    ADD_FAILURE() << "an ensemble folder resolved to one checkpoint";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("member_0"), std::string::npos) << err.what();
  }
  // Never trained over; a finished ensemble resumes to itself.
  EXPECT_THROW(TrainGrasp(Tiny({"train.ensemble=2"}), t / "run"), Error);
  EXPECT_EQ(ResumeGrasp(t / "run", {})["steps"], 4);
  EXPECT_THROW(ResumeGrasp(t / "run", {"train.epochs=3"}), OptionError);
}

TEST_F(Ensemble, AKilledEnsembleResumesToTheSameModel) {
  test::TempDir t;
  TrainGrasp(Tiny({"train.ensemble=2"}), t / "whole");
  GraspPredictor whole = GraspPredictor::FromCheckpoint(t / "whole");
  const std::vector<float> want = Raw(whole);
  // Killed while training its second member, before that member's first checkpoint.
  TrainGrasp(Tiny({"train.ensemble=2"}), t / "killed");
  fs::remove_all(t / "killed/member_1/checkpoints");
  fs::remove(t / "killed/member_1/metrics.jsonl");
  EXPECT_THROW(GraspPredictor::FromCheckpoint(t / "killed"), Error);  // an unfinished member
  const nlohmann::json r = ResumeGrasp(t / "killed", {});
  EXPECT_EQ(r["members"][1]["steps"], 2);
  GraspPredictor resumed = GraspPredictor::FromCheckpoint(t / "killed");
  EXPECT_EQ(Raw(resumed), want);  // one thread: the same weights
}

TEST_F(Ensemble, MembersMustShareInputAndOutputs) {
  test::TempDir t;
  TrainGrasp(Tiny(), t / "theta");
  TrainGrasp(Tiny({"model.angle=sincos"}), t / "sincos");
  EXPECT_THROW(GraspPredictor::FromCheckpoints({t / "theta", t / "sincos"}), OptionError);
  EXPECT_THROW(GraspPredictor::FromCheckpoints({}), OptionError);
  EXPECT_EQ(GraspPredictor::FromCheckpoints({t / "theta", t / "theta"}).members(), 2);
  try {
    ReadGraspConfig(Tiny({"train.ensemble=0"}));
    ADD_FAILURE() << "train.ensemble=0 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("train.ensemble"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspvs
