// End-to-end checks of the graspvs binary's CLI contract (DESIGN.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>

#include "graspvs/data/cornell.h"
#include "graspvs/geometry/rectangle.h"
#include "reference_geometry.h"
#include "test_util.h"

namespace graspvs {
namespace {

using test::RunGraspvs;
using test::TempDir;

using test::BoostJaccard;

// scripts/vs_servo.sh on a tiny config: dataset, round 0, one on-policy round; the folder is then a
// checkpoint the loop takes, and a second run skips every finished step.
TEST(Cli, VsServoRecipeRunsResumesAndIsACheckpoint) {
  TempDir tmp;
  tmp.Write("tiny.yaml",
            "data: {split: pairs, train_fraction: 0.8, val_fraction: 0.1, test_fraction: 0.1}\n"
            "scenes:\n  textures: [single:" + test::SampleDir() + "/pcd0153r.png, single:" + test::SampleDir() +
                "/pcd0155r.png]\n"
            "  copies: 2\n  vary_height_min: 0.35\n  vary_height_max: 0.6\n  vary_turn_deg: 180\n"
            "poses: {high: 12, mid: 12, low: 12}\n"
            "model: {name: vs1, width: 160, height: 128}\n"
            "optim: {name: adam}\ntrain: {epochs: 1, batch_size: 16, loss: relative}\n"
            "onpolicy: {episodes: 3, max_iterations: 20, keep_every: 2}\n"
            "servo: {antisymmetric: true}\n");
  // THREADS=2: the script's dataset and on-policy steps run as two processes of one thread.
  const std::string script = "ROUNDS=1 THREADS=2 GRASPVS=" + std::string(GRASPVS_BINARY) + " " +
                             GRASPVS_SOURCE_DIR + "/scripts/vs_servo.sh " + (tmp / "run") + " " + (tmp / "tiny.yaml");
  const auto r = test::RunCommand(script);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rounds = nlohmann::json::parse(test::Slurp(tmp / "run/rounds.json"));
  ASSERT_EQ(rounds.size(), 2u);
  EXPECT_EQ(rounds[0]["onpolicy"]["episodes"], 3);
  EXPECT_TRUE(rounds[1]["test_mse"].is_number());
  EXPECT_TRUE(std::filesystem::exists(tmp / "run/checkpoints/best.pt"));
  // Round 1 trained on the dataset and the on-policy episodes (links, one per scene).
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp / "run/data1")) scenes += e.is_directory();
  EXPECT_EQ(scenes, 4 + 3);
  // The on-policy step again in one process of one thread: the same files as the script's two.
  std::filesystem::create_directories(tmp / "p2");
  const auto op2 = RunGraspvs("--threads 1 -q vs-dataset onpolicy --config " + (tmp / "tiny.yaml") +
                              " --set seed=1 --vs-checkpoint " + (tmp / "run/round0") + " --from " + (tmp / "run/dataset") +
                              " --out " + (tmp / "p2/onpolicy1") + " --json");
  ASSERT_EQ(op2.exit_code, 0) << op2.err;
  EXPECT_EQ(nlohmann::json::parse(op2.out)["converged"], rounds[0]["onpolicy"]["converged"]);
  auto op1_files = test::FolderBytes(tmp / "run/onpolicy1"), op2_files = test::FolderBytes(tmp / "p2/onpolicy1");
  EXPECT_GT(op1_files.size(), 3 * 5u);
  op1_files.erase("summary.json"), op2_files.erase("summary.json");
  EXPECT_TRUE(op1_files == op2_files);
  const auto servo = RunGraspvs("-q servo --config " + std::string(GRASPVS_SOURCE_DIR) +
                                "/configs/servo_table8.yaml --set servo.scene=single:" + test::SampleDir() +
                                "/pcd0150r.png --set servo.max_iterations=5 --vs-checkpoint " + (tmp / "run") +
                                " --out " + (tmp / "servo") + " --json");
  ASSERT_EQ(servo.exit_code, 0) << servo.err;
  EXPECT_EQ(nlohmann::json::parse(servo.out)["iterations"].get<int>() > 0, true);
  const auto mtime = std::filesystem::last_write_time(tmp / "run/round0/checkpoints/best.pt");
  const auto again = test::RunCommand(script);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(std::filesystem::last_write_time(tmp / "run/round0/checkpoints/best.pt"), mtime);  // nothing retrained
  // A round killed in its first start leaves its output file beside the folder; the resume removes it.
  tmp.Write("run/round1.result.tmp", "");
  std::filesystem::remove(tmp / "run/round1/result.json");
  const auto resumed = test::RunCommand(script);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "run/round1/result.json"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "run/round1.result.tmp"));
  const auto bad = test::RunCommand(GRASPVS_SOURCE_DIR + std::string("/scripts/vs_servo.sh ") + (tmp / "r2") + " " +
                                    (tmp / "missing.yaml"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("missing.yaml not found"), std::string::npos) << bad.err;
}

TEST(Cli, InfoJson) {
  const auto r = RunGraspvs("info --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["version"], GRASPVS_VERSION);
  EXPECT_TRUE(j["models"].is_object());
  for (const char* m : {"grasp", "vs1", "vs2", "vs3", "vs4"}) EXPECT_GT(j["models"].value(m, 0), 1000000) << m;
}

TEST(Cli, VsDatasetPairsOfThePaperSizedConfig) {
  const auto r = RunGraspvs("vs-dataset pairs --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["views"], 1992 + 1890 + 1680);
  EXPECT_EQ(j["pairs"], 484168);  // vs_dataset_test.cc derives it by hand
  EXPECT_EQ(j["scenes"].size(), 20u);
  // A small change through --set: 2 scenes of 3/3/3 views.
  const auto s = RunGraspvs("vs-dataset pairs --json --set 'scenes.textures=[single:a.png, book:b.png]' "
                            "--set poses.high=6 --set poses.mid=6 --set poses.low=6");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(nlohmann::json::parse(s.out)["pairs"], 2 * (9 + 9 + 3 + 3));
}

TEST(Cli, VsDatasetErrors) {
  TempDir t;
  t.Write("c.yaml", "poses:\n  high_sd: \"0.1 0.1\"\n");
  auto r = RunGraspvs("vs-dataset make --config " + (t / "c.yaml") + " --out " + (t / "vs"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(t / "c.yaml:2: poses.high_sd must be 6 numbers"), std::string::npos) << r.err;
  r = RunGraspvs("vs-dataset make --set 'scenes.textures=[single:" + (t / "no.png") + "]' --out " + (t / "vs"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no.png: no such image file"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(t / "vs"));
  r = RunGraspvs("vs-dataset summary --root " + t.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no scene folder"), std::string::npos) << r.err;
}

// vs-dataset make --nproc 2: two worker processes, the same files as one process.
TEST(Cli, VsDatasetMakeInProcessesGivesTheSameFiles) {
  TempDir t;
  t.Write("c.yaml", "scenes:\n  textures: [single:" + test::SampleDir() + "/pcd0153r.png, single:" +
                        test::SampleDir() + "/pcd0155r.png]\n  copies: 2\n  vary_height_min: 0.4\n"
                        "  vary_height_max: 0.6\n  vary_extra_object: 1\n"
                        "poses: {high: 8, mid: 8, low: 8}\n");
  const std::string make = "--threads 1 vs-dataset make --json --config " + (t / "c.yaml");
  const auto one = RunGraspvs(make + " --out " + (t / "one"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = RunGraspvs(make + " --nproc 2 --out " + (t / "two"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  auto a = nlohmann::json::parse(one.out), b = nlohmann::json::parse(two.out);
  EXPECT_EQ(b["pairs"], a["pairs"]);
  EXPECT_EQ(b["scenes"], a["scenes"]);
  namespace fs = std::filesystem;
  auto files_one = test::FolderBytes(t / "one"), files_two = test::FolderBytes(t / "two");
  EXPECT_EQ(files_one.size(), 4 * 3 + 24 + 2u);  // per scene texture, labels, manifest; the views; preview, summary
  files_one.erase("summary.json"), files_two.erase("summary.json");
  EXPECT_TRUE(files_one == files_two);
  EXPECT_FALSE(fs::exists(t / "two.partial"));
  const auto zero = RunGraspvs(make + " --nproc 0 --out " + (t / "zero"));
  EXPECT_NE(zero.exit_code, 0);
  EXPECT_NE(zero.err.find("--nproc"), std::string::npos) << zero.err;
}

TEST(Cli, ScoreAgreesWithAPolygonReference) {
  TempDir t;
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> pos(200, 260), len(5, 60), ang(-3.14159, 3.14159);
  std::vector<Corners> gt, pred;
  for (int i = 0; i < 6; ++i) gt.push_back(ToCorners({pos(gen), pos(gen), len(gen), len(gen), ang(gen)}));
  for (int i = 0; i < 300; ++i)
    pred.push_back(ToCorners({pos(gen), pos(gen), len(gen), len(gen), ang(gen)}));
  // Also the real labels of pcd0100 against themselves and a copy of the first one.
  const auto real = ReadRectangles(test::SampleDir() + "/pcd0100cpos.txt").rects;
  WriteRectangles(t / "gt.txt", gt);
  WriteRectangles(t / "pred.txt", pred);
  const auto r = RunGraspvs("score --gt " + (t / "gt.txt") + " --pred " + (t / "pred.txt") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["predictions"].size(), pred.size());
  int successes = 0, some_overlap = 0;
  for (size_t i = 0; i < pred.size(); ++i) {
    double best = 0;  // the reference: Boost's polygon areas, angle rule applied here
    for (const auto& g : gt) {
      double d = std::fmod(std::fabs(AngleDeg(pred[i]) - AngleDeg(g)), 180.0);
      if (std::min(d, 180 - d) < 30) best = std::max(best, BoostJaccard(pred[i], g));
    }
    const auto& p = j["predictions"][i];
    EXPECT_NEAR(p["best_jaccard"].get<double>(), best, 1e-3) << "prediction " << i;
    EXPECT_EQ(p["success"].get<bool>(), best > 0.25) << "prediction " << i;
    successes += best > 0.25;
    some_overlap += best > 0;
  }
  EXPECT_GT(successes, 5);  // the random set has both outcomes
  EXPECT_LT(successes, 295);
  EXPECT_GT(some_overlap, successes);
  EXPECT_NEAR(j["success_rate"].get<double>(), successes / 300.0, 1e-12);

  const std::string real_path = test::SampleDir() + "/pcd0100cpos.txt";
  const auto self = RunGraspvs("score --gt " + real_path + " --pred " + real_path + " --json");
  ASSERT_EQ(self.exit_code, 0) << self.err;
  const auto js = nlohmann::json::parse(self.out);
  ASSERT_EQ(js["predictions"].size(), real.size());
  for (const auto& p : js["predictions"]) EXPECT_NEAR(p["best_jaccard"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(js["success_rate"], 1.0);
}

TEST(Cli, ScoreErrorsNameTheFileAndLine) {
  TempDir t;
  t.Write("gt.txt", "1 1\n5 1\n5 3\n1 3\n");
  t.Write("bad.txt", "1 1\n5 1\nfive 3\n1 3\n");
  t.Write("nan.txt", "1 1\nNaN 1\n5 3\n1 3\n");
  auto r = RunGraspvs("score --gt " + (t / "gt.txt") + " --pred " + (t / "bad.txt") + " --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");  // nothing half-written on stdout
  EXPECT_NE(r.err.find("bad.txt:3: expected two numbers"), std::string::npos) << r.err;
  r = RunGraspvs("score --gt " + (t / "gt.txt") + " --pred " + (t / "nan.txt") + " --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nan.txt:2: NaN corner"), std::string::npos) << r.err;
  r = RunGraspvs("score --gt " + (t / "missing.txt") + " --pred " + (t / "gt.txt") + " --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.txt: cannot open file"), std::string::npos) << r.err;
  r = RunGraspvs("score --gt " + (t / "gt.txt"));
  EXPECT_EQ(r.exit_code, 2);  // a command line that does not parse
  EXPECT_NE(r.err.find("--pred is required"), std::string::npos) << r.err;
  r = RunGraspvs("info --bogus");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  r = RunGraspvs("score --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("--pred"), std::string::npos) << r.out;
}

TEST(Cli, VsLabel) {
  auto r = RunGraspvs("vs-label --desired '0.288 0.344 0.532 175.8 -5.5 90' --current "
                      "'0.288, 0.344, 0.532, 175.8, -5.5, 90' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // (The parsed object is kept: a range-for over parse(...)["v"] iterates a destroyed temporary.)
  const nlohmann::json zero = nlohmann::json::parse(r.out);
  for (const auto& x : zero["v"]) EXPECT_NEAR(x.get<double>(), 0.0, 1e-15);
  // Current 0.1 m above the desired camera along its own z: go back along -z, no rotation.
  r = RunGraspvs("vs-label --desired '0 0 0 0 0 0' --current '0 0 0.1 0 0 0' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto v = nlohmann::json::parse(r.out)["v"];
  ASSERT_EQ(v.size(), 6u);
  const double expect[6] = {0, 0, -0.1, 0, 0, 0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(v[i].get<double>(), expect[i], 1e-12) << i;
  // A pure rotation of 10 deg about z: angular label -10 deg about z, in rad.
  r = RunGraspvs("vs-label --desired '0 0 0 0 0 0' --current '0 0 0 0 0 10' --json");
  EXPECT_NEAR(nlohmann::json::parse(r.out)["v"][5].get<double>(), -10 * M_PI / 180, 1e-12);
  r = RunGraspvs("vs-label --desired '0 0 0' --current '0 0 0 0 0 0' --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("--desired: expected 6 numbers"), std::string::npos) << r.err;
  // Outside the physical range: an error, not a null velocity.
  r = RunGraspvs("vs-label --desired '1e308 0 0.5 0 0 0' --current '0 0 0.5 0 0 0' --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("--desired: x = 1e+308 m is outside +-100 m"), std::string::npos) << r.err;
  r = RunGraspvs("vs-label --desired '0 0 0.5 0 0 0' --current '0 0 0.5 0 1e9 0' --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--current: beta = 1e+09 deg is outside +-3600 deg"), std::string::npos) << r.err;
  // servo --start likewise (through the config's pose keys).
  TempDir t;
  r = RunGraspvs("servo --set servo.controller=pbvs --set 'servo.start=1e308 0 0.5 0 0 0' --out " + (t / "s") + " --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(t / "s"));
  EXPECT_NE(r.err.find("servo.start is out of range: x = 1e+308 m is outside +-100 m"), std::string::npos) << r.err;
}

TEST(Cli, DatasetSummaryOfTheSample) {
  TempDir t;
  const auto r = RunGraspvs("dataset --root " + test::SampleDir() + " --out " + t.path() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["images"], 85);
  EXPECT_EQ(j["rectangles"]["positive"], 395);
  EXPECT_EQ(j["nan_rectangles_skipped"], 1);
  EXPECT_EQ(j["objects"], 23);
  EXPECT_EQ(j["instances"]["total"], 28714);
  EXPECT_EQ(j["instances"]["by_image"].size(), 85u);
  for (const std::string mode : {"iw", "ow"}) {
    long sum = 0;
    for (const std::string s : {"train", "val", "test"})
      sum += j["splits"][mode][s]["instances"].get<long>();
    EXPECT_EQ(sum, 28714) << mode;
  }
  EXPECT_NE(r.err.find("skipped 1 rectangle(s) with NaN corners (pcd0165cpos.txt #3)"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(std::filesystem::exists(t / "crops.png"));
  // The split written is the one read back: the same summary from the file.
  const auto again =
      RunGraspvs("dataset --root " + test::SampleDir() + " --splits " + (t / "splits_ow.json") + " --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["splits"]["ow"], j["splits"]["ow"]);
  const auto bad = RunGraspvs("dataset --root " + (t / "nowhere") + " --json");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("nowhere: not a directory"), std::string::npos) << bad.err;
}

// graspvs cv: the contract's JSON keys (DESIGN.md), and errors before any training.
TEST(Cli, CvJsonAndErrors) {
  TempDir t;
  const std::string tiny = " --set data.root=" + test::SampleDir() +
                           " --set crop.out_size=64 --set crop.stride=200 --set train.batch_size=8"
                           " --set train.epochs=1 --set train.max_steps=2";
  const auto r = RunGraspvs("--threads 1 -q cv --folds 2" + tiny + " --out " + (t / "cv") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"folds", "images", "accuracy", "ci95", "per_object", "per_fold", "train_seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["folds"], 2);
  EXPECT_EQ(j["images"], 85);
  EXPECT_EQ(j["ci95"].size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(t / "cv/montage.png"));
  EXPECT_TRUE(std::filesystem::exists(t / "cv/per_object.csv"));
  // Text form: the interval and a per-object table.
  const auto text = RunGraspvs("--threads 1 -q cv --resume " + (t / "cv"));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("ow cross-validation, 2 folds"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("stapler"), std::string::npos) << text.out;

  const auto again = RunGraspvs("-q cv --folds 2" + tiny + " --out " + (t / "cv") + " --json");
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(again.out, "");
  EXPECT_NE(again.err.find("is not empty: resume"), std::string::npos) << again.err;
  const auto too_many = RunGraspvs("-q cv --folds 40" + tiny + " --out " + (t / "x") + " --json");
  EXPECT_EQ(too_many.exit_code, 1);
  EXPECT_NE(too_many.err.find("--folds 40 is more than the 23 objects"), std::string::npos) << too_many.err;
  EXPECT_FALSE(std::filesystem::exists(t / "x"));
  // --rescore: the fold models scored again under test-time views, into a new folder.
  const auto re = RunGraspvs("--threads 1 -q cv --rescore " + (t / "cv") + " --set predict.rotations=2 --set predict.mirror=true --out " +
                             (t / "re") + " --json");
  ASSERT_EQ(re.exit_code, 0) << re.err;
  EXPECT_EQ(nlohmann::json::parse(re.out)["test_time_views"], 4);
  const auto re_bad = RunGraspvs("-q cv --rescore " + (t / "cv") + " --set train.epochs=3 --out " + (t / "re2"));
  EXPECT_EQ(re_bad.exit_code, 1);
  EXPECT_NE(re_bad.err.find("a rescore changes only how the trained models are scored"), std::string::npos) << re_bad.err;
  EXPECT_FALSE(std::filesystem::exists(t / "re2"));
  // --compare: the cv and its rescore, image by image, on the same folds.
  const auto cmp = RunGraspvs("-q cv --compare " + (t / "cv") + " --compare " + (t / "re") + " --json");
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  const nlohmann::json c = nlohmann::json::parse(cmp.out), cv = nlohmann::json::parse(test::Slurp(t / "cv/cv.json"));
  EXPECT_EQ(c["images"], cv["images"]);
  EXPECT_EQ(c["a"]["correct"], cv["correct"]);
  EXPECT_EQ(c["b"]["correct"], nlohmann::json::parse(re.out)["correct"]);
  EXPECT_EQ(c["both"].get<int>() + c["only_a"].get<int>(), cv["correct"].get<int>());
  EXPECT_TRUE(c["same_folds"].get<bool>());
  const auto cmp_bad = RunGraspvs("-q cv --compare " + (t / "cv"));
  EXPECT_EQ(cmp_bad.exit_code, 1);
  EXPECT_NE(cmp_bad.err.find("--compare takes two cv folders"), std::string::npos) << cmp_bad.err;
  const auto cmp_folds = RunGraspvs("-q cv --compare " + (t / "cv") + " --compare " + (t / "re") + " --folds 3");
  EXPECT_EQ(cmp_folds.exit_code, 1);
  EXPECT_NE(cmp_folds.err.find("--folds, --split and --folds-file shape a new cv"), std::string::npos) << cmp_folds.err;
}

// A run that trains on every image (configs/grasp_sample.yaml) has no test split: eval says so.
TEST(Cli, EvalOfARunWithoutATestSplit) {
  TempDir t;
  const auto train = RunGraspvs("--threads 1 -q train --config " + std::string(GRASPVS_SOURCE_DIR) +
                                "/configs/grasp_sample.yaml --set data.root=" + test::SampleDir() +
                                " --set crop.out_size=96 --set model.hypotheses=4 --set crop.stride=200"
                                " --set train.max_steps=1 --out " + (t / "run") + " --json");
  ASSERT_EQ(train.exit_code, 0) << train.err;
  const auto r = RunGraspvs("-q eval --run " + (t / "run") + " --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("the split has no test images"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace graspvs

namespace graspvs {
namespace {

TEST(Cli, PredictOutputsAndImageErrors) {
  TempDir t;
  const std::string tiny = " --set data.root=" + test::SampleDir() +
                           " --set crop.out_size=64 --set crop.stride=200 --set train.batch_size=8"
                           " --set train.epochs=1 --set train.max_steps=2";
  ASSERT_EQ(RunGraspvs("--threads 1 -q train" + tiny + " --out " + (t / "run")).exit_code, 0);
  const std::string predict = "--threads 1 -q predict --checkpoint " + (t / "run") + " --image " +
                              test::SampleDir() + "/pcd0100r.png";
  // The extension picks the format: a .jpg is JPEG bytes.
  auto r = RunGraspvs(predict + " --out " + (t / "o.jpg") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream jpg(t / "o.jpg", std::ios::binary);
  unsigned char magic[2] = {0, 0};
  jpg.read(reinterpret_cast<char*>(magic), 2);
  EXPECT_EQ(magic[0], 0xFF);
  EXPECT_EQ(magic[1], 0xD8);
  // --out naming a folder: an error naming it, and no temporary file left beside it.
  std::filesystem::create_directories(t / "dir");
  r = RunGraspvs(predict + " --out " + (t / "dir"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(t / "dir"), std::string::npos) << r.err;
  for (const auto& e : std::filesystem::directory_iterator(t.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // An output folder that cannot be created: a user error (exit 1) naming the path.
  r = RunGraspvs(predict + " --out /proc/graspvs-no/o.png");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("/proc/graspvs-no/o.png"), std::string::npos) << r.err;
  // An image over the pixel limit is refused from its header, before decoding.
  r = RunGraspvs("--max-image-pixels 1000 " + predict.substr(predict.find("-q")));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pcd0100r.png: 640 x 480 pixels is over the limit of 1000"), std::string::npos) << r.err;
  // Not an image at all.
  t.Write("fake.png", "not a png");
  r = RunGraspvs("-q predict --checkpoint " + (t / "run") + " --image " + (t / "fake.png"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("fake.png: not an image OpenCV can decode"), std::string::npos) << r.err;
}

// A video of sample photos: predict --video prints one line per frame, each the rectangle
// predict --image gives on that decoded frame, and writes the overlay video.
TEST(Cli, PredictVideoIsPredictOnEveryFrame) {
  TempDir t;
  ASSERT_EQ(RunGraspvs("--threads 1 -q train --set data.root=" + test::SampleDir() +
                       " --set crop.out_size=64 --set crop.stride=200 --set train.batch_size=8 --set train.max_steps=1"
                       " --out " + (t / "run")).exit_code, 0);
  {
    cv::VideoWriter w(t / "in.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, {640, 480});
    ASSERT_TRUE(w.isOpened());
    for (const char* id : {"0100", "0101", "0102", "0100"}) w.write(cv::imread(test::SampleDir() + "/pcd" + id + "r.png"));
  }
  const std::string predict = "--threads 1 -q predict --checkpoint " + (t / "run");
  const auto r = RunGraspvs(predict + " --video " + (t / "in.avi") + " --out " + (t / "o.avi"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("4 frames of " + (t / "in.avi")), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames/s end to end"), std::string::npos) << r.err;
  std::istringstream lines(r.out);
  std::vector<nlohmann::json> frames;
  for (std::string line; std::getline(lines, line);) frames.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(frames.size(), 5u) << r.out;  // four frames, then the summary
  EXPECT_EQ(frames[4]["summary"]["frames"], 4);
  EXPECT_GT(frames[4]["summary"]["fps"].get<double>(), 0);
  EXPECT_NEAR(frames[4]["summary"]["source_fps"].get<double>(), 30, 1e-6);
  cv::VideoCapture in(t / "in.avi");
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(frames[k]["frame"], k);
    cv::Mat f;
    ASSERT_TRUE(in.read(f));
    cv::imwrite(t / "f.png", f);  // lossless: the decoded frame itself
    const auto one = RunGraspvs(predict + " --image " + (t / "f.png") + " --json");
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const auto want = nlohmann::json::parse(one.out)["rect"];
    for (const char* key : {"x", "y", "w", "h", "theta_deg"})
      EXPECT_NEAR(frames[k]["rect"][key].get<double>(), want[key].get<double>(), 1e-3) << k << " " << key;
  }
  cv::VideoCapture overlay(t / "o.avi");
  int n = 0;
  for (cv::Mat f; overlay.read(f);) n += f.cols == 640 && f.rows == 480;
  EXPECT_EQ(n, 4);
  // One input at a time, and a video that is not there.
  auto bad = RunGraspvs(predict + " --image x.png --video " + (t / "in.avi"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("give one of --image IMG, --video FILE and --camera N"), std::string::npos) << bad.err;
  bad = RunGraspvs(predict + " --video " + (t / "none.avi"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--video " + (t / "none.avi") + ": no such file"), std::string::npos) << bad.err;
}

// servo-stream: the VS model's velocity per frame against a desired image; the same frame gives
// the same velocity, another frame another.
TEST(Cli, ServoStreamGivesTheModelsVelocityPerFrame) {
  TempDir t;
  t.Write("tiny.yaml",
          "data: {split: pairs, train_fraction: 0.8, val_fraction: 0.1, test_fraction: 0.1}\n"
          "scenes:\n  textures: [single:" + test::SampleDir() + "/pcd0153r.png]\n"
          "poses: {high: 6, mid: 6, low: 6}\n"
          "model: {name: vs1, width: 160, height: 128}\n"
          "train: {epochs: 1, batch_size: 8, max_steps: 1}\n");
  ASSERT_EQ(RunGraspvs("--threads 1 -q vs-dataset make --config " + (t / "tiny.yaml") + " --out " + (t / "ds")).exit_code, 0);
  const auto train = RunGraspvs("--threads 1 -q train --config " + (t / "tiny.yaml") + " --set data.root=" + (t / "ds") +
                                " --out " + (t / "run"));
  ASSERT_EQ(train.exit_code, 0) << train.err;
  // An image sequence (lossless): frames 0 and 1 the same photo, frame 2 another.
  int k = 0;
  for (const char* id : {"0153", "0153", "0100"})
    t.Copy(test::SampleDir() + "/pcd" + id + "r.png", "f00" + std::to_string(k++) + ".png");
  const auto r = RunGraspvs("--threads 1 -q servo-stream --vs-checkpoint " + (t / "run") + " --desired " + test::SampleDir() +
                            "/pcd0153r.png --video " + (t / "f000.png") + " --out " + (t / "o.mp4"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("3 frames of"), std::string::npos) << r.err;
  std::istringstream lines(r.out);
  std::vector<std::vector<double>> v;
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("v")) v.push_back(j["v"].get<std::vector<double>>());
    else EXPECT_EQ(j["summary"]["frames"], 3) << line;
  }
  ASSERT_EQ(v.size(), 3u) << r.out;
  for (const auto& x : v) ASSERT_EQ(x.size(), 6u);
  double same = 0, other = 0;
  for (int i = 0; i < 6; ++i) same += std::abs(v[0][i] - v[1][i]), other += std::abs(v[0][i] - v[2][i]);
  EXPECT_LT(same, 1e-9) << same << " " << other;
  EXPECT_GT(other, 1e-7) << same << " " << other;
  EXPECT_TRUE(std::filesystem::exists(t / "o.mp4"));
  const auto bad = RunGraspvs("-q servo-stream --vs-checkpoint " + (t / "run") + " --desired " + (t / "none.png") +
                              " --video " + (t / "f000.png"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("none.png"), std::string::npos) << bad.err;
  // bench times the checkpoint's model, the one VS model, and refuses to skip another in words.
  const auto bench = RunGraspvs("--threads 1 -q bench --vs-checkpoint " + (t / "run") + " --runs 2 --train-steps 0 --json");
  ASSERT_EQ(bench.exit_code, 0) << bench.err;
  const auto models = nlohmann::json::parse(bench.out)["models"];
  EXPECT_EQ(models.size(), 2u) << bench.out;  // grasp (untrained) and the checkpoint's vs1
  EXPECT_GT(models["vs1"]["batch1_ms"].get<double>(), 0.0) << bench.out;
  const auto wrong = RunGraspvs("-q bench --vs-checkpoint " + (t / "run") + " --models vs2 --runs 2 --train-steps 0");
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("holds a vs1; give --models vs1"), std::string::npos) << wrong.err;
}

// bench's training figure is of the config it is given (here bfloat16, small crops) and says
// what the loader alone cuts; a bad precision is refused naming the key.
TEST(Cli, BenchTrainingReportsPrecisionAndLoader) {
  const std::string sets = " --set data.root=" + test::SampleDir() +
                           " --set crop.out_size=64 --set train.batch_size=8";
  const auto r = RunGraspvs("--threads 1 -q bench --models grasp --runs 2 --train-steps 2 --json" + sets +
                            " --set train.precision=bfloat16");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = nlohmann::json::parse(r.out)["train"]["grasp"];
  EXPECT_EQ(t["precision"], "bfloat16") << r.out;
  EXPECT_EQ(t["batch"], 8) << r.out;
  EXPECT_GT(t["img_per_s"].get<double>(), 0.0) << r.out;
  EXPECT_GT(t["loader_crops_per_s"].get<double>(), 0.0) << r.out;
  const auto bad = RunGraspvs("-q bench --models grasp --runs 2 --train-steps 2 --set train.precision=half");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("train.precision must be float32, bfloat16 or auto, not 'half'"), std::string::npos) << bad.err;
}

TEST(Cli, BenchDecodeTimesGraspvsAndOpenCv) {
  const auto r = RunGraspvs("-q bench --decode " + test::SampleDir() + "/pcd0100r.png --runs 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto d = nlohmann::json::parse(r.out)["decode"];
  EXPECT_EQ(d["width"], 640);
  EXPECT_EQ(d["height"], 480);
  EXPECT_GT(d["graspvs_ms"].get<double>(), 0.0);
  EXPECT_NEAR(d["ratio"].get<double>(), d["graspvs_ms"].get<double>() / d["opencv_ms"].get<double>(), 1e-12);
  TempDir t;
  t.Write("bad.png", "not a png");
  const auto bad = RunGraspvs("-q bench --decode " + (t / "bad.png"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("bad.png"), std::string::npos) << bad.err;
}

TEST(Cli, ScoreRefusesAbsurdCoordinates) {
  TempDir t;
  t.Write("a.txt", "1e155 1e155\n1.1e155 1e155\n1.1e155 1.1e155\n1e155 1.1e155\n");
  const auto r = RunGraspvs("score --gt " + (t / "a.txt") + " --pred " + (t / "a.txt") + " --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("a.txt:1: corner '1e155 1e155' lies outside +-1e6 px"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace graspvs

// The root command's own messages: --version, a missing or unknown subcommand, a --threads below 1.
namespace graspvs {
namespace {

TEST(Cli, VersionPrintsTheProjectVersion) {
  const auto r = RunGraspvs("--version");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "graspvs " GRASPVS_VERSION "\n");
  EXPECT_EQ(std::string(GRASPVS_VERSION), "0.1.0");  // project(graspvs VERSION ...)
}

TEST(Cli, UnknownOrMissingSubcommandNamesTheSubcommands) {
  auto r = RunGraspvs("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("graspvs: error: give a subcommand: info, score, dataset, train, eval, predict,"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(", servo-stream"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(graspvs --help for more)"), std::string::npos) << r.err;
  r = RunGraspvs("-q --threads 1 foo --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("graspvs: error: unknown subcommand 'foo'; the subcommands are: info, score, dataset,"),
            std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("A subcommand is required"), std::string::npos) << r.err;  // not CLI11's text
  // A known subcommand with a stray word is still CLI11's message about that word.
  r = RunGraspvs("info foo");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("foo"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unknown subcommand"), std::string::npos) << r.err;
}

TEST(Cli, ThreadsBelowOneIsRefusedInWords) {
  for (const char* n : {"0", "-3"}) {
    const auto r = RunGraspvs(std::string("--threads ") + n + " info --json");
    EXPECT_EQ(r.exit_code, 1) << n;
    EXPECT_EQ(r.out, "") << n;
    EXPECT_EQ(r.err, std::string("graspvs: error: --threads must be at least 1, got ") + n + "\n");
  }
  const auto ok = RunGraspvs("--threads 1 info --json");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace graspvs
