#include "graspvs/models/trunk.h"

#include <torch/nn/functional.h>

#include "graspvs/models/batch_scope.h"
#include "graspvs/models/options.h"

namespace graspvs {

namespace F = torch::nn::functional;

ConvTrunkImpl::ConvTrunkImpl(const TrunkOptions& o) : options_(o) {
  using torch::nn::Conv2dOptions;
  conv1 = register_module("conv1", torch::nn::Conv2d(Conv2dOptions(o.in_channels, 32, 3).stride(2).padding(1)));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(32));
  conv2 = register_module("conv2", torch::nn::Conv2d(Conv2dOptions(32, 164, 3).stride(2).padding(1)));
  bn2 = register_module("bn2", torch::nn::BatchNorm2d(164));
  conv3 = register_module("conv3", torch::nn::Conv2d(Conv2dOptions(164, 96, 3).padding(1)));
  bn3 = register_module("bn3", torch::nn::BatchNorm2d(96));
  if (o.conv4) conv4 = register_module("conv4", torch::nn::Conv2d(Conv2dOptions(96, 128, 3)));
}

int64_t ConvTrunkImpl::OutputSide(int64_t s) const {
  return TrunkOutputSide(s, options_.pool_after_conv3, options_.conv4, options_.last_pool);
}

torch::Tensor ConvTrunkImpl::forward(torch::Tensor x) {
  const auto pool = F::MaxPool2dFuncOptions(2);
  x = F::max_pool2d(torch::relu(BatchNorm(*bn1, conv1(x))), pool);
  x = F::max_pool2d(torch::relu(BatchNorm(*bn2, conv2(x))), pool);
  x = torch::relu(BatchNorm(*bn3, conv3(x)));
  if (options_.pool_after_conv3) x = F::max_pool2d(x, pool);
  if (!conv4) return x;
  x = torch::relu(conv4(x));
  return options_.last_pool ? F::max_pool2d(x, pool) : x;
}

RegressionHeadImpl::RegressionHeadImpl(int64_t inputs, int64_t outputs, double dropout) {
  fc1 = register_module("fc1", torch::nn::Linear(inputs, 256));
  drop = register_module("drop", torch::nn::Dropout(dropout));
  fc2 = register_module("fc2", torch::nn::Linear(256, 256));
  out = register_module("out", torch::nn::Linear(256, outputs));
}

torch::Tensor RegressionHeadImpl::forward(torch::Tensor x) {
  x = Dropout(*drop, torch::relu(fc1(x)));
  return out(torch::relu(fc2(x)));
}

}  // namespace graspvs
