// Dynamic grasping as the paper's 70-attempt protocol, in simulation: for each target (a Cornell
// image on the table) and attempt, the camera starts at a random pose around the desired one,
// servos, then the grasp CNN's rectangle is mapped to the table and compared, in world
// coordinates, with the target's labelled grasps mapped the same way. No LibTorch.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "graspvs/data/cornell.h"
#include "graspvs/geometry/rectangle.h"
#include "graspvs/sim/sim_config.h"
#include "graspvs/config/config.h"

namespace graspvs {

struct GraspBenchOptions {
  std::string root = "datasets/cornell-sample";  // the targets: a Cornell-format folder
  int targets = 14, attempts = 5;
  Pose6 start_sd{0.05, 0.05, 0.05, 2, 2, 2};      // m and deg per axis
  double width_m = 0.555;  // the photo's width on the table: Cornell's scale in the grasp window
  double max_error_mm = 10, max_error_deg = 3;     // the VS must end this close to be called done
  SuccessRule rule;
  std::string Validate() const;  // "" or "grasp_bench.<key> ..."
};
GraspBenchOptions ReadGraspBenchOptions(const Config& c);

// Image rectangle -> table coordinates (m): each corner's ray from the camera at `pose`, cut at a
// fixed depth `depth_m` along the optical axis (the single-view assumption), then dropped onto
// the table plane (z = 0).
Corners ImageRectToTable(const Corners& image_px, const CameraIntrinsics& k, const Pose6& pose, double depth_m);

// The grasp CNN on a frame: the rectangle's corners in that frame's pixels.
using GraspDetector = std::function<Corners(const cv::Mat& bgr)>;

// {"attempts", "successes", "success_rate", "failures": {"grasp", "vs"}, "final": {...}, "per_target":
// [...]}; "final" is where the loops ended, over all attempts: how many met the stop rule, how
// many ended within max_error_mm, and medians of the final error (translation norm mm, largest
// angle deg, image px, each axis's absolute value) and of the iterations.
// Writes attempts.csv and, for each target, the final view of its first attempt with the
// predicted (red) and labelled (blue) grasps, into out_dir.
nlohmann::json RunGraspBench(const SimConfig& sim, const GraspBenchOptions& o, const VsController& controller,
                             const GraspDetector& detector, const std::string& out_dir,
                             const std::function<void(int, int)>& progress = {});

}  // namespace graspvs
