#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "controller.h"
#include "graspvs/common/error.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/sim/servo.h"
#include "graspvs/sim/servo_report.h"
#include "graspvs/sim/sim_config.h"
#include "graspvs/config/config.h"

namespace graspvs::app {

void RegisterServo(CLI::App& root) {
  auto* cmd = root.add_subcommand("servo", "closed-loop visual servoing of a simulated eye-in-hand camera");
  static std::string config, vs_checkpoint, grasp_checkpoint, scene, desired, start, controller, out;
  static std::vector<std::string> sets;
  static bool json = false;
  cmd->add_option("--config", config, "YAML config (robot.*, servo.*, camera.*, photometric.*)");
  cmd->add_option("--set", sets, "override a key: --set servo.lambda_linear=0.5 (repeatable)");
  cmd->add_option("--vs-checkpoint", vs_checkpoint, "VS checkpoint or run folder (controller cnn)");
  cmd->add_option("--grasp-checkpoint", grasp_checkpoint, "grasp checkpoint or run: run on every frame (monitoring)");
  cmd->add_option("--scene", scene, "table photo, [kind:]path (default servo.scene)");
  cmd->add_option("--desired", desired, "desired camera pose 'x y z alpha beta gamma' (default servo.desired)");
  cmd->add_option("--start", start, "start camera pose (default servo.start)");
  cmd->add_option("--controller", controller, "cnn | pbvs (default servo.controller)");
  cmd->add_option("--out", out, "report folder: trajectory.csv, plots, image strip")->required();
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    std::vector<std::string> all = sets;
    if (!scene.empty()) all.push_back("servo.scene=" + (scene.find(':') == std::string::npos ? "single:" + scene : scene));
    if (!desired.empty()) all.push_back("servo.desired=" + desired);
    if (!start.empty()) all.push_back("servo.start=" + start);
    if (!controller.empty()) all.push_back("servo.controller=" + controller);
    const Config cfg = Config::Load(config, all);
    const SimConfig s = ReadSimConfig(cfg);
    PlanarScene table = MakePlanarScene(s.scene_path, s.scene_kind, s.table.width_m, s.desired, s.table.background);
    table.relief_m = s.table.relief_m;
    if (const std::string why = ServoPosesError(table, s.camera, s.desired, s.start, s.servo); !why.empty())
      throw OptionError(s.scene_path + ": " + why);

    std::unique_ptr<VsPredictor> vs;
    const VsController control = MakeController(s, vs_checkpoint, &vs);
    std::unique_ptr<GraspPredictor> grasp;
    GraspRect last;
    FrameMonitor monitor;
    if (!grasp_checkpoint.empty()) {
      grasp = std::make_unique<GraspPredictor>(GraspPredictor::FromCheckpoint(grasp_checkpoint));
      monitor = [&](const cv::Mat& img, int) { last = grasp->Predict(img); };
    }
    const ServoResult r = RunServo(table, s.camera, s.desired, s.start, control, s.robot, s.servo, s.photo, s.seed,
                                   s.Motion(), monitor);
    WriteServoReport(r, s.desired, out);
    nlohmann::json j = ServoSummary(r);
    j["controller"] = s.controller;
    j["out"] = out;
    if (grasp) j["grasp"] = {{"x", last.x}, {"y", last.y}, {"w", last.w}, {"h", last.h}, {"theta_deg", last.theta * 180 / M_PI}};
    if (json) return PrintJson(j);
    const auto& e = j["final_error"];
    std::printf("%s: %s after %d iterations (%.2f s simulated, %.1f Hz loop)\n", s.controller.c_str(),
                r.converged ? "converged" : r.stop_reason.c_str(), r.iterations, r.sim_seconds, j["loop_hz"].get<double>());
    std::printf("  final error: %.2f %.2f %.2f mm, %.3f %.3f %.3f deg\n", e["x_mm"].get<double>(),
                e["y_mm"].get<double>(), e["z_mm"].get<double>(), e["alpha_deg"].get<double>(),
                e["beta_deg"].get<double>(), e["gamma_deg"].get<double>());
    std::printf("  report: %s (position.png, orientation.png, trajectory_3d.png, control.png, strip.png)\n", out.c_str());
  });
}

}  // namespace graspvs::app
