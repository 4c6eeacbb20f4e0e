#include <cstdio>

#include "commands.h"
#include "graspvs/geometry/pose.h"

namespace graspvs::app {

void RegisterVsLabel(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "vs-label", "the proportional camera velocity taking the current pose to the desired one");
  static std::string desired, current;
  static double lambda = 1.0;
  static bool json = false;
  cmd->add_option("--desired", desired, "desired camera pose 'x y z alpha beta gamma' (m, deg)")->required();
  cmd->add_option("--current", current, "current camera pose, same form")->required();
  cmd->add_option("--lambda", lambda, "gain (labels use 1)")->capture_default_str();
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    const auto dHc = RelativePose(PoseToMatrix(ParsePose(desired, "--desired")),
                                  PoseToMatrix(ParsePose(current, "--current")));
    const Twist v = VelocityLabel(dHc, lambda);
    if (json) {
      PrintJson({{"v", std::vector<double>(v.data(), v.data() + 6)}});
      return;
    }
    std::printf("v = [%.6f %.6f %.6f] m/s, w = [%.6f %.6f %.6f] rad/s (current camera frame)\n",
                v[0], v[1], v[2], v[3], v[4], v[5]);
  });
}

}  // namespace graspvs::app
