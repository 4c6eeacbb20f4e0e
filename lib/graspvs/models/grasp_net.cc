#include "graspvs/models/grasp_net.h"

#include <torch/nn/functional.h>

namespace graspvs {

namespace F = torch::nn::functional;

const Registry<GraspNet, ModelOptions>& GraspModels() {
  static const Registry<GraspNet, ModelOptions> r = [] {
    Registry<GraspNet, ModelOptions> r;
    r.Add("grasp_cnn", [](const ModelOptions& o) { return GraspNet(o); });
    return r;
  }();
  return r;
}

namespace {
int64_t Conv(int64_t s, int k, int stride, int pad) { return (s + 2 * pad - k) / stride + 1; }
}  // namespace

GraspNetImpl::GraspNetImpl(const ModelOptions& o) {
  using torch::nn::Conv2dOptions;
  conv1 = register_module("conv1", torch::nn::Conv2d(Conv2dOptions(3, 32, 3).stride(2).padding(1)));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(32));
  conv2 = register_module("conv2", torch::nn::Conv2d(Conv2dOptions(32, 164, 3).stride(2).padding(1)));
  bn2 = register_module("bn2", torch::nn::BatchNorm2d(164));
  conv3 = register_module("conv3", torch::nn::Conv2d(Conv2dOptions(164, 96, 3).padding(1)));
  bn3 = register_module("bn3", torch::nn::BatchNorm2d(96));
  conv4 = register_module("conv4", torch::nn::Conv2d(Conv2dOptions(96, 128, 3)));
  // 224 -> 112 -> 56 -> 28 -> 14 -> 14 -> 12 -> 6: 6 * 6 * 128 = 4,608.
  int64_t s = Conv(o.input_size, 3, 2, 1) / 2;
  s = Conv(s, 3, 2, 1) / 2;
  s = Conv(Conv(s, 3, 1, 1), 3, 1, 0) / 2;
  flatten_ = 128 * s * s;
  fc1 = register_module("fc1", torch::nn::Linear(flatten_, 256));
  drop = register_module("drop", torch::nn::Dropout(o.dropout));
  fc2 = register_module("fc2", torch::nn::Linear(256, 256));
  out = register_module("out", torch::nn::Linear(256, 5));
}

torch::Tensor GraspNetImpl::forward(torch::Tensor x) {
  x = F::max_pool2d(torch::relu(bn1(conv1(x))), F::MaxPool2dFuncOptions(2));
  x = F::max_pool2d(torch::relu(bn2(conv2(x))), F::MaxPool2dFuncOptions(2));
  x = torch::relu(bn3(conv3(x)));
  x = F::max_pool2d(torch::relu(conv4(x)), F::MaxPool2dFuncOptions(2));
  x = x.flatten(1);
  x = drop(torch::relu(fc1(x)));
  x = torch::relu(fc2(x));
  return out(x);
}

int64_t CountTrainable(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters())
    if (p.requires_grad()) n += p.numel();
  return n;
}

}  // namespace graspvs

#include "graspvs/models/catalog.h"
#include "graspvs/models/vs_nets.h"

namespace graspvs {

std::map<std::string, int64_t> TrainableParameterCounts() {
  std::map<std::string, int64_t> counts;
  // "grasp" is the contract's key for the grasp CNN (DESIGN.md: graspvs info).
  counts["grasp"] = CountTrainable(*GraspModels().Build("grasp_cnn", ModelOptions{}));
  for (const std::string& name : VsModels().Names())
    counts[name] = CountTrainable(*VsModels().Build(name, VsNetOptions{}));
  return counts;
}

int64_t PaperParameterCount(const std::string& name) {
  static const std::map<std::string, int64_t> paper = {
      {"grasp", 1548569}, {"vs1", 1549690}, {"vs2", 2906106}, {"vs3", 1850286}, {"vs4", 1533358}};
  auto it = paper.find(name);
  return it == paper.end() ? 0 : it->second;
}

}  // namespace graspvs
