#include "params.h"

#include <ros/ros.h>

#include <algorithm>
#include <cmath>

#include "graspvs/config/config.h"
#include "graspvs/data/image_io.h"

namespace graspvs::ros_node {

namespace {

const char* const kKnown[] = {"grasp_checkpoint", "vs_checkpoint",  "desired_image",    "lambda_linear",
                              "lambda_angular",   "threads",        "max_image_pixels"};

const char* TypeName(const XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a dictionary";
    default: return "of another type";
  }
}

OptionError Bad(const std::string& name, const std::string& what) { return OptionError("~" + name + " " + what); }

void ReadString(const ros::NodeHandle& nh, const std::string& name, std::string* out) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(name, v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
    throw Bad(name, std::string("must be a path (a string), got ") + TypeName(v));
  *out = static_cast<std::string>(v);
}

void ReadDouble(const ros::NodeHandle& nh, const std::string& name, double* out) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(name, v)) return;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
    *out = static_cast<double>(v);
  else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
    *out = static_cast<int>(v);
  else
    throw Bad(name, std::string("must be a number, got ") + TypeName(v));
}

void ReadInt(const ros::NodeHandle& nh, const std::string& name, int64_t* out) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(name, v)) return;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    *out = static_cast<int>(v);
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble && std::floor(static_cast<double>(v)) == static_cast<double>(v) &&
             std::fabs(static_cast<double>(v)) < 9e15) {
    *out = static_cast<int64_t>(static_cast<double>(v));  // 5e7 reads as a double
  } else {
    throw Bad(name, std::string("must be an integer, got ") + TypeName(v));
  }
}

}  // namespace

std::string NodeParams::Validate() const {
  if (grasp_checkpoint.empty() && vs_checkpoint.empty())
    return "~grasp_checkpoint or ~vs_checkpoint must be set (a run folder or a .pt file; at least one of the two)";
  if (!desired_image.empty() && vs_checkpoint.empty())
    return "~desired_image is set (" + desired_image + ") but ~vs_checkpoint is not: the desired view is for the VS model";
  if (!std::isfinite(lambda_linear) || lambda_linear < 0)
    return "~lambda_linear must be a finite number >= 0, got " + std::to_string(lambda_linear);
  if (!std::isfinite(lambda_angular) || lambda_angular < 0)
    return "~lambda_angular must be a finite number >= 0, got " + std::to_string(lambda_angular);
  if (threads < 1) return "~threads must be at least 1, got " + std::to_string(threads);
  if (max_image_pixels < 1) return "~max_image_pixels must be at least 1, got " + std::to_string(max_image_pixels);
  return "";
}

NodeParams DefaultParams() {
  const Config defaults = Config::Defaults();
  NodeParams p;
  p.lambda_linear = defaults.Get<double>("servo.lambda_linear");
  p.lambda_angular = defaults.Get<double>("servo.lambda_angular");
  p.max_image_pixels = MaxImagePixels();
  return p;
}

NodeParams ReadParams(const ros::NodeHandle& nh) {
  NodeParams p = DefaultParams();
  ReadString(nh, "grasp_checkpoint", &p.grasp_checkpoint);
  ReadString(nh, "vs_checkpoint", &p.vs_checkpoint);
  ReadString(nh, "desired_image", &p.desired_image);
  ReadDouble(nh, "lambda_linear", &p.lambda_linear);
  ReadDouble(nh, "lambda_angular", &p.lambda_angular);
  int64_t threads = p.threads;
  ReadInt(nh, "threads", &threads);
  if (threads < 1 || threads > 1024) throw Bad("threads", "must be between 1 and 1024, got " + std::to_string(threads));
  p.threads = static_cast<int>(threads);
  ReadInt(nh, "max_image_pixels", &p.max_image_pixels);
  if (const std::string why = p.Validate(); !why.empty()) throw OptionError(why);
  return p;
}

std::vector<std::string> UnknownParams(const ros::NodeHandle& nh) {
  std::vector<std::string> names, unknown;
  if (!ros::param::getParamNames(names)) return unknown;
  const std::string prefix = nh.getNamespace() + "/";
  for (const std::string& n : names) {
    if (n.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string own = n.substr(prefix.size());
    if (std::find(std::begin(kKnown), std::end(kKnown), own) == std::end(kKnown)) unknown.push_back("~" + own);
  }
  return unknown;
}

}  // namespace graspvs::ros_node
