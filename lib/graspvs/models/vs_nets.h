// The paper's visual-servoing CNNs: two 640x360 RGB images in (desired, current), six outputs
// (the proportional camera velocity [v, omega], DESIGN.md's label). Registered by name (vs1..).
// Only Model 1 exists so far (issue 4); Models 2-4 follow.
#pragma once

#include <torch/nn/module.h>

#include "graspvs/models/registry.h"
#include "graspvs/models/trunk.h"

namespace graspvs {

struct VsNetOptions {
  int width = 640, height = 360;
  double dropout = 0.5;
};

// The VS models' common interface: forward(desired, current) -> [B, 6].
class VsNetImpl : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(torch::Tensor desired, torch::Tensor current) = 0;
};

// Model 1, direct regression: the two images concatenated on channels (6 in), then the grasp
// CNN's layers with a max-pool after conv3 too: 640x360 -> 320x180 -> 160x90 -> 80x45 -> 40x22
// -> 20x11 -> 18x9 -> 9x4, so the flatten is 9 * 4 * 128 = 4,608 as in the grasp CNN.
class VsDirectImpl : public VsNetImpl {
 public:
  explicit VsDirectImpl(const VsNetOptions& options = {});
  torch::Tensor forward(torch::Tensor desired, torch::Tensor current) override;
  int64_t FlattenSize() const { return flatten_; }

 private:
  ConvTrunk trunk{nullptr};
  RegressionHead head{nullptr};
  int64_t flatten_ = 0;
};

const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions>& VsModels();

}  // namespace graspvs
