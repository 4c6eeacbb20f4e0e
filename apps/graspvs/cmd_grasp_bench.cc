#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>

#include "commands.h"
#include "controller.h"
#include "graspvs/common/error.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/sim/grasp_bench.h"
#include "graspvs/sim/sim_config.h"
#include "graspvs/config/config.h"

namespace graspvs::app {

void RegisterGraspBench(CLI::App& root) {
  auto* cmd = root.add_subcommand("grasp-bench", "the paper's 70-attempt dynamic grasping benchmark, in simulation");
  static std::string config, vs_checkpoint, grasp_checkpoint, targets, controller, out;
  static std::vector<std::string> sets;
  static bool json = false;
  cmd->add_option("--config", config, "YAML config (grasp_bench.*, servo.*, robot.*)");
  cmd->add_option("--set", sets, "override a key: --set grasp_bench.attempts=2 (repeatable)");
  cmd->add_option("--vs-checkpoint", vs_checkpoint, "VS checkpoint or run folder (controller cnn)");
  cmd->add_option("--grasp-checkpoint", grasp_checkpoint, "grasp checkpoint or run folder")->required();
  cmd->add_option("--targets", targets, "Cornell-format folder of targets (default grasp_bench.root)");
  cmd->add_option("--controller", controller, "cnn | pbvs (default servo.controller)");
  cmd->add_option("--out", out, "report folder: attempts.csv, bench.json, final views")->required();
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    std::vector<std::string> all = sets;
    if (!targets.empty()) all.push_back("grasp_bench.root=" + targets);
    if (!controller.empty()) all.push_back("servo.controller=" + controller);
    const Config cfg = Config::Load(config, all);
    const SimConfig sim = ReadSimConfig(cfg);
    const GraspBenchOptions o = ReadGraspBenchOptions(cfg);
    std::unique_ptr<VsPredictor> vs;
    const VsController control = MakeController(sim, vs_checkpoint, &vs);
    GraspPredictor grasp = GraspPredictor::FromCheckpoint(grasp_checkpoint);
    const GraspDetector detect = [&](const cv::Mat& img) { return ToCorners(grasp.Predict(img)); };
    const bool tty = !json && isatty(2);
    nlohmann::json r = RunGraspBench(sim, o, control, detect, out, [tty](int done, int total) {
      if (tty) std::fprintf(stderr, "\r  attempt %d/%d", done, total), std::fflush(stderr);
    });
    if (tty) std::fprintf(stderr, "\n");
    r["controller"] = sim.controller;
    std::ofstream(out + "/bench.json") << r.dump(1) << "\n";
    if (json) return PrintJson(r);
    std::printf("%-8s %-20s %8s %9s\n", "target", "object", "attempts", "successes");
    for (const auto& t : r["per_target"])
      std::printf("%-8d %-20s %8d %9d\n", t["target"].get<int>(), t["category"].get<std::string>().c_str(),
                  t["attempts"].get<int>(), t["successes"].get<int>());
    std::printf("%s: %d / %d successes (%.1f %%); failures: %d grasp CNN, %d VS (paper, Kinova Gen3: 85.7 %%, 6 grasp, 4 VS)\n",
                sim.controller.c_str(), r["successes"].get<int>(), r["attempts"].get<int>(),
                100 * r["success_rate"].get<double>(), r["failures"]["grasp"].get<int>(), r["failures"]["vs"].get<int>());
    const nlohmann::json& f = r["final"];
    std::printf("loop ends: %d met the stop rule, %d within %.0f mm; median %.2f mm, %.2f deg, %.2f px, %.0f iterations\n",
                f["met_stop_rule"].get<int>(), f["within_max_error_mm"].get<int>(), o.max_error_mm,
                f["median_mm"].get<double>(), f["median_deg"].get<double>(), f["median_px"].get<double>(),
                f["median_iterations"].get<double>());
  });
}

}  // namespace graspvs::app
