// graspvs_ros: the grasp CNN and the VS model beside a camera, as a ROS 1 node (docs/ros.md).
// Subscribes to `image` (sensor_msgs/Image, queue of 1: always the newest frame); publishes
// ~grasp (std_msgs/Float64MultiArray), ~grasp_polygon (geometry_msgs/PolygonStamped) and, with
// a VS model and a desired view (~desired_image or topic `desired`), ~velocity
// (geometry_msgs/TwistStamped), each with the input image's header. A thin layer over
// serve/grasp_predictor.h and serve/vs_predictor.h: no LibTorch here.
#pragma once

#include <geometry_msgs/PolygonStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float64MultiArray.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/vs_predictor.h"
#include "params.h"

namespace graspvs::ros_node {

// layout.dim[0].label of ~grasp: the 13 numbers, in image pixels and degrees.
inline constexpr const char* kGraspFields = "x,y,w,h,theta_deg,x1,y1,x2,y2,x3,y3,x4,y4";

// An 8-bit BGR image of the message (rgb8, bgr8 or mono8, through cv_bridge; bgr8 shares the
// message's memory). Error naming what is wrong: another encoding, an empty image, more pixels
// than `max_pixels`, a step or data size that does not hold width x height.
cv::Mat ImageToBgr(const sensor_msgs::ImageConstPtr& msg, int64_t max_pixels);

// ~grasp's message from `graspvs predict --json`'s "rect" object (GraspRectJson): the same numbers.
std_msgs::Float64MultiArray GraspArray(const nlohmann::json& rect);
geometry_msgs::PolygonStamped GraspPolygon(const nlohmann::json& rect, const std_msgs::Header& header);
// v = [vx, vy, vz, wx, wy, wz] (lambda = 1) scaled by the two gains.
geometry_msgs::TwistStamped Velocity(const std::array<double, 6>& v, double lambda_linear, double lambda_angular,
                                     const std_msgs::Header& header);

class GraspvsNode {
 public:
  // Loads the models and the desired image (an OptionError naming the parameter and the path
  // when one cannot be read), then advertises and subscribes.
  GraspvsNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const NodeParams& params);

 private:
  void OnImage(const sensor_msgs::ImageConstPtr& msg);
  void OnDesired(const sensor_msgs::ImageConstPtr& msg);
  void Process(const sensor_msgs::ImageConstPtr& msg);
  // The frame's share of the throttled rate line (t0: when its callback started).
  void CountFrame(const sensor_msgs::ImageConstPtr& msg, bool ok, std::chrono::steady_clock::time_point t0);

  NodeParams params_;
  std::optional<GraspPredictor> grasp_;
  std::optional<VsPredictor> vs_;
  cv::Mat desired_;  // BGR; empty until a file or a `desired` message gives one
  ros::Publisher grasp_pub_, polygon_pub_, velocity_pub_;
  ros::Subscriber image_sub_, desired_sub_;

  // The throttled rate line: frames since window_start_.
  std::chrono::steady_clock::time_point window_start_;
  int64_t window_frames_ = 0, window_failed_ = 0, window_skipped_ = 0, window_stamped_ = 0;
  double window_model_ms_ = 0, window_latency_ms_ = 0;
  std::optional<uint32_t> last_seq_;
};

}  // namespace graspvs::ros_node
