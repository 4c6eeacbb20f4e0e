// The convolutional trunk the grasp CNN and VS Model 1 share (the paper's Fig. 3 layers):
// conv 32 (3x3, s2, pad 1) + BN + pool; conv 164 (3x3, s2, pad 1) + BN + pool;
// conv 96 (3x3, s1, pad 1) + BN [+ pool, VS Model 1]; conv 128 (3x3, s1, no pad) + pool.
// ReLU after each convolution. Without conv4 it is the VS Models 2-4's encoder (conv1..conv3),
// whose decoders add their own conv4 (vs_nets.h). Also the regression head all nets end in.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/linear.h>

namespace graspvs {

struct TrunkOptions {
  int in_channels = 3;
  bool pool_after_conv3 = false;
  bool conv4 = true;  // false: stop after conv3 (and its pool), 96 channels out
  bool last_pool = true;  // false: end at conv4's map, before its pool (grasp_fcn's finer grid)
};

class ConvTrunkImpl : public torch::nn::Module {
 public:
  explicit ConvTrunkImpl(const TrunkOptions& options = {});
  torch::Tensor forward(torch::Tensor x);
  // Output side for an input side s (the same rule for width and height).
  int64_t OutputSide(int64_t s) const;
  bool pool_after_conv3() const { return options_.pool_after_conv3; }
  bool last_pool() const { return options_.last_pool; }
  int64_t OutputChannels() const { return options_.conv4 ? 128 : 96; }

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr}, conv4{nullptr};  // conv4: maybe none
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr}, bn3{nullptr};

 private:
  TrunkOptions options_;
};
TORCH_MODULE(ConvTrunk);

// The regression head both nets end in: FC 256 + ReLU + dropout; FC 256 + ReLU; linear outputs.
class RegressionHeadImpl : public torch::nn::Module {
 public:
  RegressionHeadImpl(int64_t inputs, int64_t outputs, double dropout);
  torch::Tensor forward(torch::Tensor features);

  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
  torch::nn::Dropout drop{nullptr};
};
TORCH_MODULE(RegressionHead);

}  // namespace graspvs
