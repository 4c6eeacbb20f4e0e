#include "graspvs/config/config.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "graspvs/sim/sim_config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/config/vs_config.h"
#include "test_util.h"

namespace graspvs {
namespace {

std::string ErrorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  test::TempDir t;
  t.Write("c.yaml", yaml);
  const std::string msg = test::ErrorMessage([&] { ReadGraspConfig(Config::Load(t / "c.yaml", sets)); });
  const size_t at = msg.find("c.yaml");
  return at == std::string::npos ? msg : msg.substr(at);  // drop the temp folder
}

TEST(Config, DefaultsAreThePapers) {
  const GraspTrainConfig g = ReadGraspConfig(Config::Defaults());
  EXPECT_EQ(g.optim.name, "nadam");
  EXPECT_DOUBLE_EQ(g.optim.lr, 0.002);
  EXPECT_DOUBLE_EQ(g.optim.eps, 1e-7);
  EXPECT_EQ(g.train.batch_size, 144);
  EXPECT_EQ(g.train.epochs, 30);
  EXPECT_EQ(g.crop.window, 320);
  EXPECT_EQ(g.crop.out_size, 224);
  EXPECT_DOUBLE_EQ(g.split.train, 0.84);
  EXPECT_DOUBLE_EQ(g.eval.rule.max_angle_deg, 30);
  EXPECT_EQ(g.model.input_size, 224);
}

TEST(Config, FileAndOverridesApplyInOrder) {
  test::TempDir t;
  t.Write("c.yaml", "train:\n  epochs: 3\n  batch_size: 12\ndata:\n  split: ow\n");
  const Config c = Config::Load(t / "c.yaml", {"train.epochs=5", "crop.stride=20.5"});
  const GraspTrainConfig g = ReadGraspConfig(c);
  EXPECT_EQ(g.train.epochs, 5);
  EXPECT_EQ(g.train.batch_size, 12);
  EXPECT_DOUBLE_EQ(g.crop.stride, 20.5);
  EXPECT_EQ(g.split.mode, SplitMode::kObjectWise);
  EXPECT_EQ(g.optim.lr, 0.002);  // untouched keys keep their defaults
  EXPECT_EQ(c.Where("train.epochs"), "--set train.epochs=5");
  EXPECT_EQ(c.Where("train.batch_size"), (t / "c.yaml") + ":3");
  EXPECT_EQ(c.Where("optim.lr"), "defaults");
}

TEST(Config, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(ErrorOf("train:\n  bach_size: 4\n"), "c.yaml:2: unknown key 'train.bach_size'");
  EXPECT_EQ(ErrorOf("trian:\n  epochs: 4\n"), "c.yaml:1: unknown key 'trian'");
  EXPECT_EQ(ErrorOf("train:\n  batch_size: many\n"),
            "c.yaml:2: train.batch_size must be an integer, got 'many'");
  EXPECT_EQ(ErrorOf("crop:\n  stride: 0\n"), "c.yaml:2: crop.stride must be >= 1 px");
  EXPECT_EQ(ErrorOf("optim:\n  lr: -1\n"), "c.yaml:2: optim.lr must be > 0");
  EXPECT_EQ(ErrorOf("data:\n  split: random\n"), "c.yaml:2: data.split must be iw or ow");
  EXPECT_EQ(ErrorOf("train: 5\n"), "c.yaml:1: 'train' is a section: give keys under it");
  EXPECT_EQ(ErrorOf("seed:\n  x: 1\n"), "c.yaml:1: 'seed' takes a single value");
  EXPECT_EQ(ErrorOf("train:\n  epochs: [1, 2]\n"), "c.yaml:2: 'train.epochs' takes a single value");
  EXPECT_EQ(ErrorOf("data:\n  test_fraction: 0.5\n"),
            "c.yaml:2: data.train_fraction + data.val_fraction + data.test_fraction must sum to 1");
  EXPECT_EQ(ErrorOf("eval:\n  overlays: -1\n"), "c.yaml:2: eval.overlays must be >= 0");
  EXPECT_EQ(ErrorOf("train:\n  loss: relative\n"),
            "c.yaml:2: train.loss must be mse or l1 for the grasp CNN (relative is for VS models)");
  EXPECT_EQ(ErrorOf("train:\n  target: best\n"), "c.yaml:2: train.target must be fixed, nearest or central");
  EXPECT_EQ(ErrorOf("train:\n  weight_position: 0\n"), "c.yaml:2: train.weight_position must be in (0, 1e6]");
  EXPECT_EQ(ErrorOf("", {"train.weight_angle=-1"}),
            "--set train.weight_angle=-1: train.weight_angle must be in (0, 1e6]");
  EXPECT_NE(ErrorOf("train: {epochs: 3\n").find("c.yaml:"), std::string::npos);  // bad YAML
  EXPECT_EQ(ErrorOf("", {"train.epoch=3"}), "--set train.epoch=3: unknown key 'train.epoch'");
  EXPECT_EQ(ErrorOf("", {"train.epochs=0"}), "--set train.epochs=0: train.epochs must be >= 1");
  EXPECT_EQ(ErrorOf("train:\n  precision: float16\n"),
            "c.yaml:2: train.precision must be float32, bfloat16 or auto, not 'float16'");
  EXPECT_EQ(ErrorOf("", {"train.device=gpu"}), "--set train.device=gpu: train.device must be cpu, cuda or cuda:N, not 'gpu'");
  EXPECT_EQ(ErrorOf("train:\n  device: 'cuda:'\n"), "c.yaml:2: train.device must be cpu, cuda or cuda:N, not 'cuda:'");
  EXPECT_EQ(ErrorOf("", {"train.device=cuda:x"}), "--set train.device=cuda:x: train.device must be cpu, cuda or cuda:N, not 'cuda:x'");
  EXPECT_EQ(ErrorOf("", {"train.select=best"}), "--set train.select=best: train.select must be val or last, not 'best'");
  EXPECT_EQ(ErrorOf("", {"train"}), "--set train: expected key=value");
  EXPECT_EQ(ErrorOf("", {"train=3"}), "--set train=3: 'train' is a section");
  EXPECT_EQ(ErrorOf("", {"scenes.textures=[{a: 1}]"}),
            "--set scenes.textures=[{a: 1}]: 'scenes.textures' items must be single values");
  // A key given twice (YAML's last-wins would hide the first): both lines named.
  const std::string twice = ErrorOf("train:\n  epochs: 3\n  batch_size: 8\n  epochs: 5\n");
  EXPECT_EQ(twice.rfind("c.yaml:4: 'train.epochs' is given twice (also at ", 0), 0u) << twice;
  EXPECT_NE(twice.find("c.yaml:2)"), std::string::npos) << twice;
  EXPECT_EQ(ErrorOf("seed: 1\nseed: 1\n").rfind("c.yaml:2: 'seed' is given twice", 0), 0u);
  // A list or map as a key is YAML but no key (found by fuzz_config).
  EXPECT_EQ(ErrorOf("[seed]: 1\n"), "c.yaml:1: a key must be a plain name, not a list or map");
  EXPECT_EQ(ErrorOf("train:\n  {epochs: 1}: 2\n"), "c.yaml:2: a key must be a plain name, not a list or map");
}

TEST(Config, DeviceNames) {
  for (const char* ok : {"cpu", "cuda", "cuda:0", "cuda:12"}) EXPECT_TRUE(IsDeviceName(ok)) << ok;
  for (const char* bad : {"", "CPU", "gpu", "cuda:", "cuda:123", "cuda:-1", "cuda0", "mps"}) EXPECT_FALSE(IsDeviceName(bad)) << bad;
}

TEST(Config, DumpRoundTripsThroughFromYaml) {
  const Config c = Config::Load("", {"train.epochs=7", "data.split=ow", "data.split_file=x.json"});
  const Config back = Config::FromYaml(c.Dump(), "stored");
  EXPECT_EQ(back.Dump(), c.Dump());
  EXPECT_EQ(back.Get<int>("train.epochs"), 7);
  EXPECT_EQ(back.Get<std::string>("data.split_file"), "x.json");
  EXPECT_EQ(Config::Defaults().Get<std::string>("data.split_file"), "");
}

TEST(Config, ListKeys) {
  test::TempDir t;
  t.Write("c.yaml", "scenes:\n  textures:\n    - single:a.png\n    - book:b.png\n");
  EXPECT_EQ(Config::Load(t / "c.yaml").GetList("scenes.textures"),
            (std::vector<std::string>{"single:a.png", "book:b.png"}));
  EXPECT_EQ(Config::Load("", {"scenes.textures=[glossy:c.png]"}).GetList("scenes.textures"),
            std::vector<std::string>{"glossy:c.png"});
  auto message = [&](const std::string& yaml, const std::vector<std::string>& sets = {}) -> std::string {
    t.Write("d.yaml", yaml);
    try {
      Config::Load(t / "d.yaml", sets);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message("scenes:\n  textures: a.png\n").find("d.yaml:2: 'scenes.textures' takes a list"), std::string::npos);
  EXPECT_NE(message("scenes:\n  textures: [[a]]\n").find("items must be single values"), std::string::npos);
  EXPECT_NE(message("seed: [1, 2]\n").find("d.yaml:1: 'seed' takes a single value"), std::string::npos);
  EXPECT_NE(message("", {"scenes.textures=a.png"}).find("expected a list"), std::string::npos);
}

// Every config the repo ships loads and passes its typed checks (a renamed key fails here).
TEST(Config, ShippedConfigsValidate) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(GRASPVS_SOURCE_DIR) + "/configs")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Config c = Config::Load(entry.path().string());
    EXPECT_NO_THROW({
      if (IsVsConfig(c)) {
        ReadVsTrainConfig(c);
      } else {
        ReadGraspConfig(c);
      }
      ReadVsMakeOptions(c);
      ReadSimConfig(c);
    });
    ++n;
  }
  EXPECT_GE(n, 14);
  const VsTrainConfig servo = ReadVsTrainConfig(Config::Load(std::string(GRASPVS_SOURCE_DIR) + "/configs/vs_servo.yaml"));
  EXPECT_EQ(servo.loss, "relative");
  EXPECT_EQ(servo.train.epochs, 8);  // round 0 of scripts/vs_servo.sh
  const VsMakeOptions scenes = ReadVsMakeOptions(Config::Load(std::string(GRASPVS_SOURCE_DIR) + "/configs/vs_servo.yaml"));
  EXPECT_EQ(scenes.NumScenes(), 192);
  EXPECT_EQ(scenes.vary.height_min, 0.35);  // the range of desired heights...
  EXPECT_EQ(scenes.vary.width_min, 0.4);    // ...and of texture widths
  EXPECT_EQ(scenes.vary.width_max, 1.2);
  // The unseen scenes of the recipe's Table 6: none of its photos is one the recipe trains on.
  const VsMakeOptions test_scenes =
      ReadVsMakeOptions(Config::Load(std::string(GRASPVS_SOURCE_DIR) + "/configs/vs_servo_test.yaml"));
  EXPECT_EQ(test_scenes.NumScenes(), 44);
  ASSERT_EQ(test_scenes.scenes.size(), 22u);
  for (const VsSceneSpec& t : test_scenes.scenes)
    for (const VsSceneSpec& u : scenes.scenes) EXPECT_NE(t.path, u.path);
}

}  // namespace
}  // namespace graspvs
