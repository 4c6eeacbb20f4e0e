// graspvs_ros's ~parameters (docs/ros.md): read from the parameter server once, at start-up, and
// checked before anything loads. No LibTorch.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspvs/common/error.h"

namespace ros {
class NodeHandle;
}

namespace graspvs::ros_node {

struct NodeParams {
  std::string grasp_checkpoint;  // ~grasp_checkpoint: a run folder or a .pt ("": no grasp output)
  std::string vs_checkpoint;     // ~vs_checkpoint: a VS run folder or .pt ("": no velocity)
  std::string desired_image;     // ~desired_image: the desired view, a file ("": topic `desired`)
  double lambda_linear = 1;      // ~lambda_linear, ~lambda_angular: gains on the VS model's velocity
  double lambda_angular = 1;
  int threads = 1;               // ~threads: LibTorch threads, set once
  int64_t max_image_pixels = 0;  // ~max_image_pixels: largest image decoded or accepted

  // "" or the violated constraint, the parameter first ("~threads must be at least 1, got 0").
  std::string Validate() const;
};

// The defaults: lambda_* from the config schema's servo.lambda_linear / servo.lambda_angular
// (lib/graspvs/config/defaults.cc), max_image_pixels graspvs' MaxImagePixels(), threads 1.
NodeParams DefaultParams();

// The node's private parameters over DefaultParams(); a value of the wrong type or out of range
// is an OptionError naming the parameter.
NodeParams ReadParams(const ros::NodeHandle& private_nh);

// Private parameters the node does not know (a typo such as ~grasp_chekpoint), as "~name".
std::vector<std::string> UnknownParams(const ros::NodeHandle& private_nh);

}  // namespace graspvs::ros_node
