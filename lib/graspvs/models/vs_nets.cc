#include "graspvs/models/vs_nets.h"

#include <torch/nn/functional.h>

namespace graspvs {

namespace F = torch::nn::functional;

namespace {
int64_t Conv(int64_t s, int k, int stride, int pad) { return (s + 2 * pad - k) / stride + 1; }
}  // namespace

VsDirectImpl::VsDirectImpl(const VsNetOptions& o) {
  using torch::nn::Conv2dOptions;
  conv1 = register_module("conv1", torch::nn::Conv2d(Conv2dOptions(6, 32, 3).stride(2).padding(1)));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(32));
  conv2 = register_module("conv2", torch::nn::Conv2d(Conv2dOptions(32, 164, 3).stride(2).padding(1)));
  bn2 = register_module("bn2", torch::nn::BatchNorm2d(164));
  conv3 = register_module("conv3", torch::nn::Conv2d(Conv2dOptions(164, 96, 3).padding(1)));
  bn3 = register_module("bn3", torch::nn::BatchNorm2d(96));
  conv4 = register_module("conv4", torch::nn::Conv2d(Conv2dOptions(96, 128, 3)));
  auto side = [](int64_t s) {
    s = Conv(s, 3, 2, 1) / 2;
    s = Conv(s, 3, 2, 1) / 2;
    s = Conv(s, 3, 1, 1) / 2;
    return Conv(s, 3, 1, 0) / 2;
  };
  flatten_ = 128 * side(o.width) * side(o.height);
  fc1 = register_module("fc1", torch::nn::Linear(flatten_, 256));
  drop = register_module("drop", torch::nn::Dropout(o.dropout));
  fc2 = register_module("fc2", torch::nn::Linear(256, 256));
  out = register_module("out", torch::nn::Linear(256, 6));
}

torch::Tensor VsDirectImpl::forward(torch::Tensor desired, torch::Tensor current) {
  torch::Tensor x = torch::cat({desired, current}, 1);
  const auto pool = F::MaxPool2dFuncOptions(2);
  x = F::max_pool2d(torch::relu(bn1(conv1(x))), pool);
  x = F::max_pool2d(torch::relu(bn2(conv2(x))), pool);
  x = F::max_pool2d(torch::relu(bn3(conv3(x))), pool);
  x = F::max_pool2d(torch::relu(conv4(x)), pool);
  x = drop(torch::relu(fc1(x.flatten(1))));
  return out(torch::relu(fc2(x)));
}

const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions>& VsModels() {
  static const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions> r = [] {
    Registry<std::shared_ptr<VsNetImpl>, VsNetOptions> r;
    r.Add("vs1", [](const VsNetOptions& o) { return std::make_shared<VsDirectImpl>(o); });
    return r;
  }();
  return r;
}

}  // namespace graspvs
