// graspvs export through the binary: the three formats of a trained run, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace graspvs {
namespace {

using test::RunGraspvs;
using test::TempDir;

// `graspvs predict`'s rectangle (run) and the Python twin's (its exported weights) on a sample image.
void PredictBoth(const std::string& run, const std::string& weights, const std::string& image, nlohmann::json* ours,
                 nlohmann::json* twin) {
  const std::string img = test::SampleDir() + "/" + image;
  const auto a = RunGraspvs("--threads 1 -q predict --checkpoint " + run + " --image " + img + " --json");
  const auto b = test::RunCommand("PYTHONPATH=" + std::string(GRASPVS_SOURCE_DIR) + "/python " + GRASPVS_PYTHON +
                                  " -m graspvs.predict --threads 1 --weights " + weights + " --image " + img + " --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  *ours = nlohmann::json::parse(a.out).at("rect");
  *twin = nlohmann::json::parse(b.out).at("rect");
}

TEST(Cli, ExportFormatsAndErrors) {
  TempDir t;
  // Test-time views on, so that the twin's window, views and merge are checked too.
  const std::string tiny = " --set data.root=" + test::SampleDir() +
                           " --set crop.stride=200 --set train.batch_size=8 --set train.epochs=1 --set train.max_steps=1"
                           " --set predict.rotations=4 --set predict.mirror=true";
  ASSERT_EQ(RunGraspvs("--threads 1 -q train" + tiny + " --out " + (t / "run")).exit_code, 0);
  for (const std::string format : {"weights", "torchscript", "onnx"}) {
    const std::string out = t / ("m." + format);
    const auto r = RunGraspvs("-q export --checkpoint " + (t / "run") + " --format " + format + " --out " + out + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("format"), format);
    EXPECT_EQ(j.at("model"), "grasp_cnn");
    EXPECT_EQ(j.at("kind"), "grasp");
    EXPECT_EQ(j.at("inputs").at(0).at("shape"), nlohmann::json({1, 3, 224, 224}));
    EXPECT_EQ(j.at("bytes").get<int64_t>(), static_cast<int64_t>(std::filesystem::file_size(out)));
    // The weights alone (6.2 MB), not the optimiser state the checkpoint also holds (18.6 MB).
    EXPECT_LT(j.at("bytes").get<int64_t>(), 7000000);
  }
  // The Python twin on the weights file prints what graspvs predict prints (but its own "ms").
  for (const std::string image : {"pcd0100r.png", "pcd0150r.png"}) {
    nlohmann::json a, b;
    ASSERT_NO_FATAL_FAILURE(PredictBoth(t / "run", t / "m.weights", image, &a, &b));
    for (const char* k : {"x", "y", "w", "h"})
      EXPECT_NEAR(a.at(k).get<double>(), b.at(k).get<double>(), 1e-3) << image << " " << k;
    // The angle is the mean of 8 views' doubled-angle vectors: for a one-step model they nearly
    // cancel, which magnifies float32's last bits (oneDNN's kernels against PyTorch's) to 1e-3
    // deg on an AMD EPYC; the corners below bound what that moves, to 1e-3 px.
    EXPECT_NEAR(a.at("theta_deg").get<double>(), b.at("theta_deg").get<double>(), 1e-2) << image;
    for (int q = 0; q < 4; ++q)
      for (int c = 0; c < 2; ++c)
        EXPECT_NEAR(a.at("corners")[q][c].get<double>(), b.at("corners")[q][c].get<double>(), 1e-3) << image;
  }
  const auto text = RunGraspvs("-q export --checkpoint " + (t / "run") + " --format onnx --out " + (t / "t.onnx"));
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("grasp_cnn (grasp, 1548369 trainable parameters) as onnx"), std::string::npos) << text.out;

  const auto bad_format = RunGraspvs("-q export --checkpoint " + (t / "run") + " --format tflite --out " + (t / "x"));
  EXPECT_EQ(bad_format.exit_code, 1);
  EXPECT_NE(bad_format.err.find("--format must be weights, torchscript or onnx, got 'tflite'"), std::string::npos)
      << bad_format.err;
  const auto folder = RunGraspvs("-q export --checkpoint " + (t / "run") + " --format onnx --out " + t.path());
  EXPECT_EQ(folder.exit_code, 1);
  EXPECT_NE(folder.err.find("is a folder"), std::string::npos) << folder.err;
  t.Write("junk.pt", "junk");
  const auto junk = RunGraspvs("-q export --checkpoint " + (t / "junk.pt") + " --format weights --out " + (t / "j.pt"));
  EXPECT_EQ(junk.exit_code, 1);
  EXPECT_NE(junk.err.find("junk.pt: not a graspvs checkpoint"), std::string::npos) << junk.err;
  EXPECT_FALSE(std::filesystem::exists(t / "j.pt"));
  EXPECT_FALSE(std::filesystem::exists(t / "x"));
}

// The shipped grasp recipe's network (configs/grasp_sample.yaml: grasp_fcn, 6 x 6 cells of three
// angle anchors, a head of two 3x3 convolutions of 256): exported, its weights file in the Python twin gives graspvs predict's rectangle.
TEST(Cli, ExportOfTheShippedGraspNetwork) {
  TempDir t;
  const std::string tiny = " --config " + std::string(GRASPVS_SOURCE_DIR) + "/configs/grasp_sample.yaml --set data.root=" +
                           test::SampleDir() + " --set crop.stride=200 --set train.batch_size=8 --set train.epochs=1" +
                           " --set train.max_steps=2";
  ASSERT_EQ(RunGraspvs("--threads 1 -q train" + tiny + " --out " + (t / "run")).exit_code, 0);
  const auto r = RunGraspvs("-q export --checkpoint " + (t / "run") + " --format weights --out " + (t / "m.weights") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("model"), "grasp_fcn");
  EXPECT_EQ(j.at("parameters"), 1192033);  // docs/models.md: 301,388 + 295,168 + 590,080 + 5,397
  EXPECT_EQ(j.at("output").at("hypotheses"), 108);  // 36 cells x 3 anchors
  for (const std::string image : {"pcd0100r.png", "pcd0150r.png"}) {
    nlohmann::json a, b;
    ASSERT_NO_FATAL_FAILURE(PredictBoth(t / "run", t / "m.weights", image, &a, &b));
    for (const char* k : {"x", "y", "w", "h", "theta_deg"})
      EXPECT_NEAR(a.at(k).get<double>(), b.at(k).get<double>(), 1e-3) << image << " " << k;
  }
}

}  // namespace
}  // namespace graspvs
