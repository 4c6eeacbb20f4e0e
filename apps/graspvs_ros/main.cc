// graspvs_ros: the ROS 1 node (docs/ros.md; node.h says what it subscribes and publishes).
//   build/graspvs_ros _grasp_checkpoint:=runs/grasp_sample image:=/camera/image_raw
#include <ros/ros.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>

#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"
#include "graspvs/serve/runtime.h"
#include "node.h"
#include "params.h"

namespace {

const char kUsage[] =
    "graspvs_ros " GRASPVS_VERSION ": the grasp CNN and the VS model as a ROS 1 node (docs/ros.md)\n"
    "  graspvs_ros _grasp_checkpoint:=RUN [_vs_checkpoint:=RUN [_desired_image:=IMG]] [image:=TOPIC]\n"
    "subscribes: image (sensor_msgs/Image: rgb8, bgr8, mono8), desired (sensor_msgs/Image, with a VS model)\n"
    "publishes:  ~grasp (std_msgs/Float64MultiArray: x,y,w,h,theta_deg,x1,y1,..,y4, pixels),\n"
    "            ~grasp_polygon (geometry_msgs/PolygonStamped), ~velocity (geometry_msgs/TwistStamped)\n"
    "parameters: ~grasp_checkpoint, ~vs_checkpoint (at least one), ~desired_image, ~lambda_linear,\n"
    "            ~lambda_angular, ~threads (1), ~max_image_pixels\n";

// graspvs' own log lines (spdlog) into rosconsole, so that they reach stderr/stdout and /rosout
// like the node's.
class RosconsoleSink : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& m) override {
    const std::string text(m.payload.data(), m.payload.size());
    switch (m.level) {
      case spdlog::level::trace:
      case spdlog::level::debug: ROS_DEBUG("graspvs: %s", text.c_str()); break;
      case spdlog::level::info: ROS_INFO("graspvs: %s", text.c_str()); break;
      case spdlog::level::warn: ROS_WARN("graspvs: %s", text.c_str()); break;
      default: ROS_ERROR("graspvs: %s", text.c_str()); break;
    }
  }
  void flush_() override {}
};

}  // namespace

int main(int argc, char** argv) {
  graspvs::KeepFreedMemory();  // before the first large allocation
  // rosconsole writes INFO and DEBUG to stdout: a line at a time, also into a file or a pipe.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ros::init(argc, argv, "graspvs_ros");  // takes the remappings and _param:=value out of argv
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "-h") || !std::strcmp(argv[i], "--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!std::strcmp(argv[i], "--version")) {
      std::puts("graspvs_ros " GRASPVS_VERSION);
      return 0;
    }
    std::fprintf(stderr, "graspvs_ros: error: unexpected argument '%s' (parameters are _name:=value)\n%s", argv[i],
                 kUsage);
    return 2;
  }
  auto logger = std::make_shared<spdlog::logger>("graspvs", std::make_shared<RosconsoleSink>());
  logger->set_level(spdlog::level::debug);  // rosconsole's level decides what shows
  spdlog::set_default_logger(logger);

  ros::NodeHandle nh, private_nh("~");
  try {
    const graspvs::ros_node::NodeParams params = graspvs::ros_node::ReadParams(private_nh);
    for (const std::string& name : graspvs::ros_node::UnknownParams(private_nh))
      ROS_WARN("%s is not a graspvs_ros parameter: ignored (a typo?)", name.c_str());
    graspvs::SetMaxImagePixels(params.max_image_pixels);
    graspvs::InitThreads(params.threads);  // once, before any model work
    graspvs::ros_node::GraspvsNode node(nh, private_nh, params);
    ros::spin();
  } catch (const graspvs::Error& e) {
    ROS_FATAL("%s", e.what());
    return 1;
  } catch (const std::exception& e) {
    ROS_FATAL("internal error: %s", e.what());
    return 3;
  }
  return 0;
}
