#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/config/config.h"
#include "graspvs/data/image_io.h"
#include "graspvs/train/grasp_train.h"

namespace graspvs::app {

namespace {
// graspvs' decoder (data/image_io.h) against OpenCV's imdecode on one file's bytes, run after
// run in turn so that both see the same machine load: median ms of each and their ratio.
nlohmann::json BenchDecode(const std::string& path, int runs) {
  const std::string bytes = ReadImageBytes(path);
  const cv::Mat reference = DecodeImage(bytes, path);  // a clear error on a bad file
  const std::vector<uchar> buf(bytes.begin(), bytes.end());
  std::vector<double> ours, opencv;
  auto time = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  for (int i = 0; i < runs + 3; ++i) {  // 3 warm-up rounds
    const double a = time([&] { DecodeImage(bytes, path); });
    const double b = time([&] { cv::imdecode(buf, cv::IMREAD_COLOR); });
    if (i >= 3) ours.push_back(a), opencv.push_back(b);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double m_ours = median(ours), m_opencv = median(opencv);
  return {{"image", path}, {"width", reference.cols}, {"height", reference.rows}, {"runs", runs},
          {"graspvs_ms", m_ours}, {"opencv_ms", m_opencv}, {"ratio", m_ours / m_opencv}};
}
}  // namespace

void RegisterBench(CLI::App& root) {
  auto* cmd = root.add_subcommand("bench", "batch-1 latency of each model on the fast inference path");
  static std::string checkpoint, vs_checkpoint, decode;
  static bool one_view = false;
  static int runs = 200, train_steps = 5;
  static std::vector<std::string> sets;
  static std::vector<std::string> names = {"grasp", "vs1", "vs2", "vs3", "vs4"};
  static bool json = false;
  cmd->add_option("--checkpoint", checkpoint, "grasp checkpoint (default: untrained weights; same speed)");
  cmd->add_option("--vs-checkpoint", vs_checkpoint,
                  "a VS checkpoint: its model is the one VS model timed, at its own size");
  cmd->add_flag("--one-view", one_view, "time the grasp network on one view, whatever test-time views the checkpoint asks for");
  cmd->add_option("--runs", runs, "timed runs per model (median reported)")->capture_default_str();
  cmd->add_option("--models", names, "models to time (grasp, vs1..vs4; VS at 640x360, untrained weights)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--train-steps", train_steps,
                  "timed training steps at the default batch (144) on the sample; 0: skip")
      ->capture_default_str();
  cmd->add_option("--set", sets, "config override for the training measurement (e.g. train.batch_size=32)");
  cmd->add_option("--decode", decode,
                  "time only image decoding: graspvs' decoder against OpenCV's imdecode on this file, in turn");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([cmd] {
    if (!decode.empty()) {
      if (runs < 1) throw OptionError("--runs must be at least 1, got " + std::to_string(runs));
      const nlohmann::json d = BenchDecode(decode, runs);
      if (json) {
        PrintJson({{"cpu", CpuName()}, {"decode", d}});
        return;
      }
      std::printf("%s, 1 thread: decoding %s (%d x %d), median of %d\n  graspvs %.3f ms, OpenCV imdecode %.3f ms, "
                  "ratio %.2f\n",
                  CpuName().c_str(), decode.c_str(), d["width"].get<int>(), d["height"].get<int>(), runs,
                  d["graspvs_ms"].get<double>(), d["opencv_ms"].get<double>(), d["ratio"].get<double>());
      return;
    }
    nlohmann::json models = nlohmann::json::object();
    auto report = [&](const std::string& name, double ms) {
      models[name] = {{"batch1_ms", ms}, {"fps", 1000.0 / ms}};
    };
    // With --vs-checkpoint the VS model timed is the checkpoint's, at its own size, whatever VS
    // names --models gives (an explicit other one is an error, not a silent skip).
    const bool models_given = cmd->get_option("--models")->count() > 0;
    bool vs_timed = false;
    for (const std::string& name : names) {
      if (name == "grasp") {
        GraspPredictor grasp =
            checkpoint.empty() ? GraspPredictor::Untrained() : GraspPredictor::FromCheckpoint(checkpoint);
        if (one_view) grasp.SetTestTime(TestTimeAugment{});
        report(name, grasp.MedianLatencyMs(runs));
      } else if (vs_checkpoint.empty()) {
        report(name, VsPredictor::Untrained(name).MedianLatencyMs(runs));  // throws on an unknown name
      } else if (!vs_timed) {
        VsPredictor vs = VsPredictor::FromCheckpoint(vs_checkpoint);
        if (models_given && vs.name() != name)
          throw OptionError("--models " + name + ": --vs-checkpoint " + vs_checkpoint + " holds a " + vs.name() +
                            "; give --models " + vs.name() + " (or leave --models out)");
        report(vs.name(), vs.MedianLatencyMs(runs));
        vs_timed = true;
      }
    }
    nlohmann::json result = {{"threads", TorchThreads()}, {"cpu", CpuName()}, {"models", models}};
    if (train_steps > 0)
      result["train"]["grasp"] = BenchGraspTraining(Config::Load("", sets), 2, train_steps);
    if (json) {
      PrintJson(result);
      return;
    }
    std::printf("%s, %d threads\n", CpuName().c_str(), TorchThreads());
    for (const auto& [name, m] : models.items())
      std::printf("  %-6s %7.3f ms  %7.1f fps\n", name.c_str(), m["batch1_ms"].get<double>(),
                  m["fps"].get<double>());
    if (result.contains("train"))
      std::printf("  training (grasp, batch %d, %s, data pipeline included): %.1f img/s; the loader alone: "
                  "%.0f crops/s on one thread\n",
                  result["train"]["grasp"]["batch"].get<int>(),
                  result["train"]["grasp"]["precision"].get<std::string>().c_str(),
                  result["train"]["grasp"]["img_per_s"].get<double>(),
                  result["train"]["grasp"]["loader_crops_per_s"].get<double>());
  });
}

}  // namespace graspvs::app
