#include <cmath>
#include <cstdio>

#include "commands.h"
#include "graspvs/common/error.h"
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
    auto pose = [](const std::string& text, const std::string& flag) {
      const Pose6 p = ParsePose(text, flag);
      if (const std::string why = PoseRangeError(p); !why.empty()) throw OptionError(flag + ": " + why);
      return p;
    };
    if (!std::isfinite(lambda) || std::abs(lambda) > 1e6) throw OptionError("--lambda must be a finite gain, |lambda| <= 1e6");
    const auto dHc = RelativePose(PoseToMatrix(pose(desired, "--desired")), PoseToMatrix(pose(current, "--current")));
    const Twist v = VelocityLabel(dHc, lambda);
    if (!v.allFinite()) throw Error("vs-label: the velocity is not finite for these poses (a bug: please report)");
    if (json) {
      PrintJson({{"v", std::vector<double>(v.data(), v.data() + 6)}});
      return;
    }
    std::printf("v = [%.6f %.6f %.6f] m/s, w = [%.6f %.6f %.6f] rad/s (current camera frame)\n",
                v[0], v[1], v[2], v[3], v[4], v[5]);
  });
}

}  // namespace graspvs::app
