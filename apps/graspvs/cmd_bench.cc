#include <cstdio>

#include "commands.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/config/config.h"
#include "graspvs/train/grasp_train.h"

namespace graspvs::app {

void RegisterBench(CLI::App& root) {
  auto* cmd = root.add_subcommand("bench", "batch-1 latency of each model on the fast inference path");
  static std::string checkpoint, vs_checkpoint;
  static bool one_view = false;
  static int runs = 200, train_steps = 5;
  static std::vector<std::string> sets;
  static std::vector<std::string> names = {"grasp", "vs1", "vs2", "vs3", "vs4"};
  static bool json = false;
  cmd->add_option("--checkpoint", checkpoint, "grasp checkpoint (default: untrained weights; same speed)");
  cmd->add_option("--vs-checkpoint", vs_checkpoint,
                  "a VS checkpoint: of the VS models, only its own is timed, at its own size");
  cmd->add_flag("--one-view", one_view, "time the grasp network on one view, whatever test-time views the checkpoint asks for");
  cmd->add_option("--runs", runs, "timed runs per model (median reported)")->capture_default_str();
  cmd->add_option("--models", names, "models to time (grasp, vs1..vs4; VS at 640x360, untrained weights)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--train-steps", train_steps,
                  "timed training steps at the default batch (144) on the sample; 0: skip")
      ->capture_default_str();
  cmd->add_option("--set", sets, "config override for the training measurement (e.g. train.batch_size=32)");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    nlohmann::json models = nlohmann::json::object();
    auto report = [&](const std::string& name, double ms) {
      models[name] = {{"batch1_ms", ms}, {"fps", 1000.0 / ms}};
    };
    for (const std::string& name : names) {
      if (name == "grasp") {
        GraspPredictor grasp =
            checkpoint.empty() ? GraspPredictor::Untrained() : GraspPredictor::FromCheckpoint(checkpoint);
        if (one_view) grasp.SetTestTime(TestTimeAugment{});
        report(name, grasp.MedianLatencyMs(runs));
      } else if (!vs_checkpoint.empty()) {
        VsPredictor vs = VsPredictor::FromCheckpoint(vs_checkpoint);
        if (vs.name() != name) continue;  // --models lists it; the checkpoint is another model
        report(name, vs.MedianLatencyMs(runs));
      } else {
        report(name, VsPredictor::Untrained(name).MedianLatencyMs(runs));  // throws on an unknown name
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
      std::printf("  training (grasp, batch %d, data pipeline included): %.1f img/s\n",
                  result["train"]["grasp"]["batch"].get<int>(),
                  result["train"]["grasp"]["img_per_s"].get<double>());
  });
}

}  // namespace graspvs::app
