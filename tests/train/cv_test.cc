// graspvs cv: every image scored once by a model that never saw its object; resumable per fold.
#include "graspvs/train/cv.h"

#include <gtest/gtest.h>
#include <torch/cuda.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "graspvs/data/cornell.h"
#include "graspvs/data/splits.h"
#include "graspvs/common/stats.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/runtime.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

// Tiny folds: 64 px inputs, one coarse crop per image, 3 steps each.
Config Tiny() {
  return Config::Load("", {"data.root=" + test::SampleDir(), "crop.out_size=64", "crop.stride=200",
                           "train.batch_size=8", "train.epochs=1", "train.max_steps=3",
                           "train.log_every=100", "seed=4", "data.val_fraction=0.05",
                           "data.train_fraction=0.8"});
}

nlohmann::json Read(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class Cv : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { InitThreads(1); }
};

TEST_F(Cv, EveryImageScoredOnceByAModelThatNeverSawItsObject) {
  test::TempDir t;
  const nlohmann::json r = CrossValidate(Tiny(), CvOptions{3, "ow", ""}, t / "cv");
  const CornellDataset ds = LoadCornell(test::SampleDir());
  EXPECT_EQ(r["folds"], 3);
  EXPECT_EQ(r["images"], 85);
  const int correct = r["correct"].get<int>();
  EXPECT_DOUBLE_EQ(r["accuracy"].get<double>(), correct / 85.0);
  const auto [lo, hi] = WilsonInterval(correct, 85);
  EXPECT_DOUBLE_EQ(r["ci95"][0].get<double>(), lo);
  EXPECT_DOUBLE_EQ(r["ci95"][1].get<double>(), hi);

  std::map<int, int> scored;  // image id -> times
  int fold_sum = 0;
  for (int k = 0; k < 3; ++k) {
    const std::string dir = t / ("cv/fold_" + std::to_string(k));
    const nlohmann::json score = Read(dir + "/score.json");
    // The fold's model trained on none of its test objects.
    const Splits trained = ReadSplits(dir + "/splits.json", ds);
    std::set<int> trained_objects;
    for (const auto* v : {&trained.train, &trained.val})
      for (int id : *v) trained_objects.insert(ds.images[ds.IndexOf(id)].object_id);
    for (const auto& im : score["per_image"]) {
      ++scored[im["id"].get<int>()];
      EXPECT_FALSE(trained_objects.count(im["object"].get<int>())) << "object " << im["object"] << " fold " << k;
    }
    EXPECT_EQ(score["images"].get<size_t>(), score["per_image"].size());
    fold_sum += score["correct"].get<int>();
  }
  EXPECT_EQ(fold_sum, correct);
  EXPECT_EQ(scored.size(), 85u);
  for (const auto& [id, n] : scored) EXPECT_EQ(n, 1) << "image " << id;
  int object_images = 0, object_correct = 0;
  for (const auto& o : r["per_object"]) object_images += o["images"].get<int>(), object_correct += o["correct"].get<int>();
  EXPECT_EQ(object_images, 85);
  EXPECT_EQ(object_correct, correct);
  EXPECT_EQ(r["per_object"].size(), 23u);
  const cv::Mat montage = cv::imread(t / "cv/montage.png");
  EXPECT_EQ(montage.cols, 10 * 240 + 11 * 4);  // 10 tiles a row
  EXPECT_EQ(montage.rows, 9 * 240 + 10 * 4);   // 85 images: 9 rows
  EXPECT_EQ(Read(t / "cv/cv.json")["correct"], correct);

  // A killed cv resumes: a scored fold is kept, a fold with a checkpoint resumes from it and a
  // fold with nothing trains again; the result is the uninterrupted one.
  fs::remove(t / "cv/cv.json");
  fs::remove(t / "cv/fold_1/score.json");
  fs::remove_all(t / "cv/fold_2");
  const nlohmann::json again = ResumeCrossValidation(t / "cv");
  EXPECT_EQ(again["correct"], r["correct"]);
  EXPECT_EQ(again["per_object"], r["per_object"]);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(again["per_fold"][k]["correct"], r["per_fold"][k]["correct"]) << "fold " << k;
  EXPECT_TRUE(Read(t / "cv/fold_1/score.json")["resumed"].get<bool>());
  EXPECT_FALSE(Read(t / "cv/fold_2/score.json")["resumed"].get<bool>());

  // Never over another's folder.
  EXPECT_THROW(CrossValidate(Tiny(), CvOptions{3, "ow", ""}, t / "cv"), Error);
}

TEST_F(Cv, ImageWiseFoldsAndReusedFoldFiles) {
  test::TempDir t;
  const nlohmann::json r = CrossValidate(Tiny(), CvOptions{2, "iw", ""}, t / "iw");
  EXPECT_EQ(r["split"], "iw");
  EXPECT_EQ(r["images"], 85);
  const nlohmann::json again = CrossValidate(Tiny(), CvOptions{5, "ow", t / "iw/folds.json"}, t / "again");
  EXPECT_EQ(again["folds"], 2);  // the file's folds, not --folds
  EXPECT_EQ(again["split"], "iw");
  EXPECT_EQ(Read(t / "again/folds.json"), Read(t / "iw/folds.json"));
}

TEST_F(Cv, RescoreScoresTheSameModelsUnderOtherTestTimeViews) {
  test::TempDir t;
  const nlohmann::json r = CrossValidate(Tiny(), CvOptions{2, "ow", ""}, t / "cv");
  // No change: the same scores, image by image, and nothing trained.
  const nlohmann::json same = RescoreCrossValidation({t / "cv"}, {}, t / "same");
  EXPECT_EQ(same["correct"], r["correct"]);
  EXPECT_EQ(Read(t / "same/fold_1/score.json")["per_image"], Read(t / "cv/fold_1/score.json")["per_image"]);
  EXPECT_FALSE(fs::exists(t / "same/fold_0/checkpoints"));
  EXPECT_EQ(Read(t / "same/fold_0/score.json")["model"], t / "cv/fold_0");
  EXPECT_EQ(same["train_seconds"], r["train_seconds"]);
  // 4 rotations: each fold's predictions change (a tiny model is not rotation-invariant).
  const nlohmann::json turned = RescoreCrossValidation({t / "cv"}, {"predict.rotations=4"}, t / "turned");
  EXPECT_EQ(turned["test_time_views"], 4);
  EXPECT_EQ(turned["images"], 85);
  EXPECT_NE(Read(t / "turned/fold_0/score.json")["per_image"], Read(t / "cv/fold_0/score.json")["per_image"]);
  // Only scoring keys; never over a folder; only a finished cv.
  EXPECT_THROW(RescoreCrossValidation({t / "cv"}, {"train.epochs=3"}, t / "x"), OptionError);
  EXPECT_THROW(RescoreCrossValidation({t / "cv"}, {}, t / "turned"), Error);
  fs::remove(t / "cv/fold_1/score.json");
  EXPECT_THROW(RescoreCrossValidation({t / "cv"}, {}, t / "y"), Error);
}

// train.select=last in a rescore: each fold's last epoch, as if its run had been trained with
// train.select=last (with one thread the same weights: the selection changes no step).
TEST_F(Cv, RescoreWithSelectLastScoresEachFoldsLastEpoch) {
  test::TempDir t;
  const Config two_epochs = Tiny().With({"train.max_steps=0", "train.epochs=2"});
  CrossValidate(two_epochs, CvOptions{2, "ow", ""}, t / "val");
  const nlohmann::json last = CrossValidate(two_epochs.With({"train.select=last"}),
                                            CvOptions{2, "ow", t / "val/folds.json"}, t / "last");
  const nlohmann::json r = RescoreCrossValidation({t / "val"}, {"train.select=last"}, t / "r");
  EXPECT_EQ(Read(t / "r/fold_1/score.json")["model"], t / "val/fold_1/checkpoints/last.pt");
  EXPECT_EQ(r["correct"], last["correct"]);
  for (const std::string f : {"/fold_0", "/fold_1"})
    EXPECT_EQ(Read(t / "r" + f + "/score.json")["per_image"], Read(t / "last" + f + "/score.json")["per_image"]) << f;
}

// Several cv runs on the same folds: each fold scored by the ensemble of their fold models.
TEST_F(Cv, RescoreOfSeveralRunsScoresEachFoldByTheirEnsemble) {
  test::TempDir t;
  const nlohmann::json a = CrossValidate(Tiny(), CvOptions{2, "ow", ""}, t / "a");
  const nlohmann::json b = CrossValidate(Tiny().With({"seed=5"}), CvOptions{2, "ow", t / "a/folds.json"}, t / "b");
  const nlohmann::json e = RescoreCrossValidation({t / "a", t / "b"}, {}, t / "e");
  EXPECT_EQ(e["images"], 85);
  EXPECT_DOUBLE_EQ(e["train_seconds"].get<double>(), a["train_seconds"].get<double>() + b["train_seconds"].get<double>());
  const nlohmann::json fold = Read(t / "e/fold_0/score.json");
  EXPECT_EQ(fold["members"], 2);
  EXPECT_EQ(fold["model"], nlohmann::json({t / "a/fold_0", t / "b/fold_0"}));
  // The rectangle scored is the two models' averaged prediction on that image.
  const CornellDataset ds = LoadCornell(test::SampleDir());
  GraspPredictor both = GraspPredictor::FromCheckpoints({t / "a/fold_0", t / "b/fold_0"});
  const nlohmann::json& im = fold["per_image"][0];
  const GraspRect r = both.Predict(cv::imread(ds.images[ds.IndexOf(im["id"].get<int>())].image_path));
  EXPECT_NEAR(im["rect"]["x"].get<double>(), r.x, 1e-6);
  EXPECT_NEAR(im["rect"]["y"].get<double>(), r.y, 1e-6);
  EXPECT_NEAR(im["rect"]["theta_deg"].get<double>(), r.theta * 180 / M_PI, 1e-6);
  // Other folds are refused: each member must have tested the fold's images.
  CrossValidate(Tiny().With({"seed=6"}), CvOptions{2, "ow", ""}, t / "c");
  ASSERT_NE(Read(t / "c/folds.json"), Read(t / "a/folds.json"));
  EXPECT_THROW(RescoreCrossValidation({t / "a", t / "c"}, {}, t / "x"), OptionError);
}

// train.ensemble in a cv: each fold trains and is scored as an ensemble, and a fold killed in
// its second member resumes to the same scores.
TEST_F(Cv, EnsembleFoldsTrainScoreAndResume) {
  test::TempDir t;
  const nlohmann::json r = CrossValidate(Tiny().With({"train.ensemble=2"}), CvOptions{2, "ow", ""}, t / "cv");
  EXPECT_EQ(r["images"], 85);
  const nlohmann::json fold = Read(t / "cv/fold_1/score.json");
  EXPECT_EQ(fold["members"], 2);
  EXPECT_TRUE(fs::exists(t / "cv/fold_1/member_1/checkpoints/best.pt"));
  fs::remove(t / "cv/fold_1/score.json");
  fs::remove_all(t / "cv/fold_1/member_1");
  fs::remove(t / "cv/cv.json");
  const nlohmann::json again = ResumeCrossValidation(t / "cv");
  EXPECT_EQ(again["correct"], r["correct"]);
  EXPECT_EQ(Read(t / "cv/fold_1/score.json")["per_image"], fold["per_image"]);
}

TEST_F(Cv, BadInputFailsBeforeAnyTraining) {
  test::TempDir t;
  auto error_of = [&](const Config& cfg, const CvOptions& o) {
    try {
      CrossValidate(cfg, o, t / "bad");
    } catch (const Error& e) {
      EXPECT_FALSE(fs::exists(t / "bad/fold_0")) << "trained before failing: " << e.what();
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(Tiny(), {24, "ow", ""}).find("more than the 23 objects"), std::string::npos);
  EXPECT_NE(error_of(Tiny(), {1, "ow", ""}).find("--folds must be >= 2"), std::string::npos);
  EXPECT_NE(error_of(Tiny(), {3, "xx", ""}).find("--split must be ow or iw"), std::string::npos);
  // A z.txt that does not cover every image.
  for (int id : {100, 101, 102, 103, 104, 105})
    for (const char* suffix : {"r.png", "cpos.txt", "cneg.txt"}) {
      const std::string name = "pcd0" + std::to_string(id) + suffix;
      t.Copy(test::SampleDir() + "/" + name, "small/" + name);
    }
  t.Write("small/z.txt", "100 0 a\n101 0 a\n102 1 b\n103 1 b\n104 2 c\n");
  EXPECT_NE(error_of(Tiny().With({"data.root=" + (t / "small")}), {2, "ow", ""}).find("z.txt"), std::string::npos);
  EXPECT_NE(error_of(Tiny().With({"model.name=vs1"}), {2, "ow", ""}).find("VS model"), std::string::npos);
  if (!torch::cuda::is_available()) {  // a device the folds cannot train on: nothing written at all
    EXPECT_NE(error_of(Tiny().With({"train.device=cuda"}), {2, "ow", ""}).find("train.device is cuda, but"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(t / "bad"));
  }
}

}  // namespace
}  // namespace graspvs
