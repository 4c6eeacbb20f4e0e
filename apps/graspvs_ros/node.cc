#include "node.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>


#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"

namespace graspvs::ros_node {

namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// "~grasp_checkpoint (runs/x): <what>": the parameter and the path, then the library's words.
OptionError LoadError(const std::string& param, const std::string& path, const std::exception& e) {
  return OptionError("~" + param + " (" + path + "): " + e.what());
}

}  // namespace

cv::Mat ImageToBgr(const sensor_msgs::ImageConstPtr& msg, int64_t max_pixels) {
  namespace enc = sensor_msgs::image_encodings;
  const std::string& e = msg->encoding;
  int channels = 0;
  if (e == enc::BGR8 || e == enc::RGB8)
    channels = 3;
  else if (e == enc::MONO8)
    channels = 1;
  else
    throw DataError("encoding '" + e + "' is not one graspvs_ros takes (rgb8, bgr8, mono8)");
  const uint64_t w = msg->width, h = msg->height;
  if (w == 0 || h == 0) throw DataError("an empty image (" + std::to_string(w) + "x" + std::to_string(h) + ")");
  if (w * h > static_cast<uint64_t>(max_pixels))
    throw DataError(std::to_string(w) + "x" + std::to_string(h) + " is over ~max_image_pixels (" +
                    std::to_string(max_pixels) + ")");
  if (msg->step < w * channels || static_cast<uint64_t>(msg->data.size()) < msg->step * h)
    throw DataError(std::to_string(w) + "x" + std::to_string(h) + " " + e + " with step " + std::to_string(msg->step) +
                    " needs " + std::to_string(w * channels) + " bytes a row and " + std::to_string(msg->step * h) +
                    " in all; the message has step " + std::to_string(msg->step) + " and " +
                    std::to_string(msg->data.size()) + " bytes");
  try {
    return cv_bridge::toCvShare(msg, enc::BGR8)->image;
  } catch (const cv_bridge::Exception& x) {
    throw DataError(std::string("cv_bridge: ") + x.what());
  }
}

std_msgs::Float64MultiArray GraspArray(const nlohmann::json& rect) {
  std_msgs::Float64MultiArray m;
  m.layout.dim.resize(1);
  m.layout.dim[0].label = kGraspFields;
  m.layout.dim[0].size = 13;
  m.layout.dim[0].stride = 13;
  m.layout.data_offset = 0;
  m.data.reserve(13);
  for (const char* k : {"x", "y", "w", "h", "theta_deg"}) m.data.push_back(rect.at(k).get<double>());
  for (const auto& c : rect.at("corners")) {
    m.data.push_back(c.at(0).get<double>());
    m.data.push_back(c.at(1).get<double>());
  }
  return m;
}

geometry_msgs::PolygonStamped GraspPolygon(const nlohmann::json& rect, const std_msgs::Header& header) {
  geometry_msgs::PolygonStamped m;
  m.header = header;
  for (const auto& c : rect.at("corners")) {
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(c.at(0).get<double>());
    p.y = static_cast<float>(c.at(1).get<double>());
    p.z = 0;
    m.polygon.points.push_back(p);
  }
  return m;
}

geometry_msgs::TwistStamped Velocity(const std::array<double, 6>& v, double lambda_linear, double lambda_angular,
                                     const std_msgs::Header& header) {
  geometry_msgs::TwistStamped m;
  m.header = header;
  m.twist.linear.x = lambda_linear * v[0];
  m.twist.linear.y = lambda_linear * v[1];
  m.twist.linear.z = lambda_linear * v[2];
  m.twist.angular.x = lambda_angular * v[3];
  m.twist.angular.y = lambda_angular * v[4];
  m.twist.angular.z = lambda_angular * v[5];
  return m;
}

GraspvsNode::GraspvsNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const NodeParams& p) : params_(p) {
  if (!p.grasp_checkpoint.empty()) {
    try {
      grasp_.emplace(GraspPredictor::FromCheckpoint(p.grasp_checkpoint));
    } catch (const std::exception& e) {
      throw LoadError("grasp_checkpoint", p.grasp_checkpoint, e);
    }
    const TestTimeAugment& t = grasp_->test_time();
    ROS_INFO("grasp CNN: %s (%lld parameters, %d test-time views)", grasp_->checkpoint().c_str(),
             static_cast<long long>(grasp_->parameters()), t.Views());
  }
  if (!p.vs_checkpoint.empty()) {
    try {
      vs_.emplace(VsPredictor::FromCheckpoint(p.vs_checkpoint));
    } catch (const std::exception& e) {
      throw LoadError("vs_checkpoint", p.vs_checkpoint, e);
    }
    ROS_INFO("VS model: %s (%s at %dx%d, %lld parameters); gains: lambda_linear %g, lambda_angular %g",
             vs_->checkpoint().c_str(), vs_->name().c_str(), vs_->options().width, vs_->options().height,
             static_cast<long long>(vs_->parameters()), p.lambda_linear, p.lambda_angular);
    if (!p.desired_image.empty()) {
      try {
        desired_ = ReadImage(p.desired_image);
      } catch (const std::exception& e) {
        throw LoadError("desired_image", p.desired_image, e);
      }
      ROS_INFO("desired view: %s (%dx%d); a message on %s replaces it", p.desired_image.c_str(), desired_.cols,
               desired_.rows, nh.resolveName("desired").c_str());
    }
  }
  if (grasp_) {
    grasp_pub_ = pnh.advertise<std_msgs::Float64MultiArray>("grasp", 10);
    polygon_pub_ = pnh.advertise<geometry_msgs::PolygonStamped>("grasp_polygon", 10);
  }
  if (vs_) {
    velocity_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("velocity", 10);
    desired_sub_ = nh.subscribe("desired", 1, &GraspvsNode::OnDesired, this, ros::TransportHints().tcpNoDelay());
  }
  // A queue of one: a frame that arrives while the last one is predicted replaces the waiting one.
  image_sub_ = nh.subscribe("image", 1, &GraspvsNode::OnImage, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO("listening on %s", image_sub_.getTopic().c_str());
}

void GraspvsNode::OnDesired(const sensor_msgs::ImageConstPtr& msg) {
  try {
    desired_ = ImageToBgr(msg, params_.max_image_pixels).clone();  // the message's memory goes
    ROS_INFO_THROTTLE(5, "desired view from %s: %dx%d", desired_sub_.getTopic().c_str(), desired_.cols, desired_.rows);
  } catch (const Error& e) {
    ROS_ERROR_THROTTLE(5, "%s: desired image ignored: %s", desired_sub_.getTopic().c_str(), e.what());
  }
}

void GraspvsNode::OnImage(const sensor_msgs::ImageConstPtr& msg) {
  const auto t0 = std::chrono::steady_clock::now();
  bool ok = false;
  try {
    Process(msg);
    ok = true;
  } catch (const std::exception& e) {  // the frame is dropped; the node goes on with the next
    ROS_ERROR_THROTTLE(5, "%s: frame %u (stamp %.6f) dropped: %s", image_sub_.getTopic().c_str(), msg->header.seq,
                       msg->header.stamp.toSec(), e.what());
  }
  CountFrame(msg, ok, t0);
}

void GraspvsNode::Process(const sensor_msgs::ImageConstPtr& msg) {
  const cv::Mat bgr = ImageToBgr(msg, params_.max_image_pixels);
  double grasp_ms = 0, vs_ms = 0;
  if (grasp_) {
    const auto t0 = std::chrono::steady_clock::now();
    const nlohmann::json rect = GraspRectJson(grasp_->Predict(bgr));
    grasp_ms = MsSince(t0);
    grasp_pub_.publish(GraspArray(rect));  // finite: the predictor refuses a non-finite output  // Float64MultiArray has no header: ~grasp_polygon carries it
    polygon_pub_.publish(GraspPolygon(rect, msg->header));
  }
  if (vs_) {
    if (desired_.empty()) {
      ROS_WARN_ONCE("no desired view yet (~desired_image, or a message on %s): no velocity published until one comes",
                    desired_sub_.getTopic().c_str());
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      const std::array<double, 6> v = vs_->Predict(desired_, bgr);
      vs_ms = MsSince(t0);  // v is finite: the predictor refuses a non-finite output
      velocity_pub_.publish(Velocity(v, params_.lambda_linear, params_.lambda_angular, msg->header));
    }
  }
  ROS_DEBUG("frame %u (%dx%d %s): grasp %.2f ms, VS %.2f ms", msg->header.seq, bgr.cols, bgr.rows,
            msg->encoding.c_str(), grasp_ms, vs_ms);
}

void GraspvsNode::CountFrame(const sensor_msgs::ImageConstPtr& msg, bool ok, std::chrono::steady_clock::time_point t0) {
  if (window_frames_ == 0 && !last_seq_) window_start_ = t0;  // the first window starts at the first frame
  // header.seq, when the publisher numbers its frames: the gaps are frames the queue of one
  // replaced while the node was busy.
  const uint32_t seq = msg->header.seq;
  if (last_seq_ && seq > *last_seq_) window_skipped_ += seq - *last_seq_ - 1;
  last_seq_ = seq;
  ++window_frames_;
  if (!ok) ++window_failed_;
  window_model_ms_ += MsSince(t0);
  if (!msg->header.stamp.isZero()) {
    window_latency_ms_ += (ros::Time::now() - msg->header.stamp).toSec() * 1e3;
    ++window_stamped_;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - window_start_).count();
  if (s < 5) return;
  ROS_INFO("%.1f frames/s over %.1f s (%lld frames, %lld dropped as bad, %lld skipped while busy); %.2f ms a frame in "
           "the node, %.1f ms from stamp to result",
           window_frames_ / s, s, static_cast<long long>(window_frames_), static_cast<long long>(window_failed_),
           static_cast<long long>(window_skipped_), window_model_ms_ / window_frames_,
           window_stamped_ ? window_latency_ms_ / window_stamped_ : 0.0);
  window_start_ = std::chrono::steady_clock::now();
  window_frames_ = window_failed_ = window_skipped_ = window_stamped_ = 0;
  window_model_ms_ = window_latency_ms_ = 0;
}

}  // namespace graspvs::ros_node
