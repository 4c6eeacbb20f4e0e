// The paper's visual-servoing CNNs: two RGB images in (desired, current; 640x360 in the paper),
// six outputs (the proportional camera velocity [v, omega], DESIGN.md's label). Registered by
// name: vs1..vs4 (docs/models.md has their layers and parameter counts against the paper's).
#pragma once

#include <torch/nn/module.h>

#include "graspvs/models/correlation.h"
#include "graspvs/models/options.h"
#include "graspvs/models/registry.h"
#include "graspvs/models/trunk.h"

namespace graspvs {

// The VS models' common interface: forward(desired, current) -> [B, 6], inputs [B, 3, H, W]
// normalised RGB (ImageToInput), H x W as in the options the model was built with.
class VsNetImpl : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(torch::Tensor desired, torch::Tensor current) = 0;
};

// What Models 2-4 put after their encoder(s): conv4 128 (3x3, no pad) + ReLU + 2x2 max-pool, then
// the regression head. `side_w` x `side_h` is the map it receives (20x11 at 640x360).
class VsDecoderImpl : public torch::nn::Module {
 public:
  VsDecoderImpl(int64_t in_channels, int64_t side_w, int64_t side_h, int64_t outputs, double dropout);
  torch::Tensor forward(torch::Tensor features);
  int64_t FlattenSize() const { return flatten_; }

  torch::nn::Conv2d conv4{nullptr};
  RegressionHead head{nullptr};

 private:
  int64_t flatten_ = 0;
};
TORCH_MODULE(VsDecoder);

// Model 1, direct regression: the two images concatenated on channels (6 in), then the grasp
// CNN's layers with a max-pool after conv3 too: 640x360 -> 320x180 -> 160x90 -> 80x45 -> 40x22
// -> 20x11 -> 18x9 -> 9x4, so the flatten is 9 * 4 * 128 = 4,608 as in the grasp CNN.
class VsDirectImpl : public VsNetImpl {
 public:
  explicit VsDirectImpl(const VsNetOptions& options = {});
  torch::Tensor forward(torch::Tensor desired, torch::Tensor current) override;
  int64_t FlattenSize() const { return flatten_; }

  ConvTrunk trunk{nullptr};
  RegressionHead head{nullptr};

 private:
  int64_t flatten_ = 0;
};

// Model 2, one shared encoder and two decoders: the concatenated pair (6 channels) through
// conv1..conv3 (+ pool, 96 x 20 x 11 at 640x360), then a "linear" decoder for v[0:3] and an
// "angular" one for v[3:6], each with its own conv4 and regression head (3 outputs).
class VsSharedEncoderImpl : public VsNetImpl {
 public:
  explicit VsSharedEncoderImpl(const VsNetOptions& options = {});
  torch::Tensor forward(torch::Tensor desired, torch::Tensor current) override;

  ConvTrunk encoder{nullptr};
  VsDecoder linear{nullptr}, angular{nullptr};
};

// Model 3, two encoders (separate weights, conv1..conv3 + pool on one 3-channel image each),
// their features concatenated on channels (desired first: 192 x 20 x 11), one decoder (6 outputs).
class VsTwoEncoderImpl : public VsNetImpl {
 public:
  explicit VsTwoEncoderImpl(const VsNetOptions& options = {});
  torch::Tensor forward(torch::Tensor desired, torch::Tensor current) override;

  ConvTrunk encoder_desired{nullptr}, encoder_current{nullptr};
  VsDecoder decoder{nullptr};
};

// Model 4, two encoders as Model 3, then the FlowNet correlation of the desired image's features
// (f1) with the current one's (f2), and one decoder on the correlation channels alone (25 at the
// default +-4 cells in steps of 2).
class VsCorrelationImpl : public VsNetImpl {
 public:
  explicit VsCorrelationImpl(const VsNetOptions& options = {});
  torch::Tensor forward(torch::Tensor desired, torch::Tensor current) override;

  ConvTrunk encoder_desired{nullptr}, encoder_current{nullptr};
  Correlation correlation{nullptr};
  VsDecoder decoder{nullptr};
};

// vs1..vs4. Building checks the options (VsNetOptions::Validate) and throws OptionError.
const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions>& VsModels();

}  // namespace graspvs
