#include "graspvs/models/vs_nets.h"

#include <torch/torch.h>

#include "graspvs/common/error.h"

namespace graspvs {

namespace {

namespace F = torch::nn::functional;

// The encoder of Models 2-4: conv1..conv3 with the pool after conv3, 96 channels out.
ConvTrunk Encoder(int in_channels) { return ConvTrunk(TrunkOptions{in_channels, true, false}); }

int64_t EncoderSide(int s) { return TrunkOutputSide(s, true, false); }

}  // namespace

VsDecoderImpl::VsDecoderImpl(int64_t in_channels, int64_t side_w, int64_t side_h, int64_t outputs,
                             double dropout) {
  conv4 = register_module("conv4", torch::nn::Conv2d(torch::nn::Conv2dOptions(in_channels, 128, 3)));
  flatten_ = 128 * ((side_w - 2) / 2) * ((side_h - 2) / 2);
  TORCH_CHECK(flatten_ > 0, "VsDecoder: a ", side_w, "x", side_h, " map leaves no features after conv4 and its pool");
  head = register_module("head", RegressionHead(flatten_, outputs, dropout));
}

torch::Tensor VsDecoderImpl::forward(torch::Tensor x) {
  x = F::max_pool2d(torch::relu(conv4(x)), F::MaxPool2dFuncOptions(2));
  return head->forward(x.flatten(1));
}

VsDirectImpl::VsDirectImpl(const VsNetOptions& o) {
  trunk = register_module("trunk", ConvTrunk(TrunkOptions{6, !o.fine_grid}));
  flatten_ = 128 * trunk->OutputSide(o.width) * trunk->OutputSide(o.height);
  head = register_module("head", RegressionHead(flatten_, 6, o.dropout));
}

torch::Tensor VsDirectImpl::forward(torch::Tensor desired, torch::Tensor current) {
  return head->forward(trunk->forward(torch::cat({desired, current}, 1)).flatten(1));
}

VsSharedEncoderImpl::VsSharedEncoderImpl(const VsNetOptions& o) {
  const int64_t w = EncoderSide(o.width), h = EncoderSide(o.height);
  encoder = register_module("encoder", Encoder(6));
  linear = register_module("linear", VsDecoder(96, w, h, 3, o.dropout));
  angular = register_module("angular", VsDecoder(96, w, h, 3, o.dropout));
}

torch::Tensor VsSharedEncoderImpl::forward(torch::Tensor desired, torch::Tensor current) {
  const torch::Tensor f = encoder->forward(torch::cat({desired, current}, 1));
  return torch::cat({linear->forward(f), angular->forward(f)}, 1);
}

VsTwoEncoderImpl::VsTwoEncoderImpl(const VsNetOptions& o) {
  encoder_desired = register_module("encoder_desired", Encoder(3));
  encoder_current = register_module("encoder_current", Encoder(3));
  decoder = register_module("decoder", VsDecoder(192, EncoderSide(o.width), EncoderSide(o.height), 6, o.dropout));
}

torch::Tensor VsTwoEncoderImpl::forward(torch::Tensor desired, torch::Tensor current) {
  return decoder->forward(torch::cat({encoder_desired->forward(desired), encoder_current->forward(current)}, 1));
}

VsCorrelationImpl::VsCorrelationImpl(const VsNetOptions& o) {
  encoder_desired = register_module("encoder_desired", Encoder(3));
  encoder_current = register_module("encoder_current", Encoder(3));
  correlation = register_module("correlation", Correlation(CorrelationOptions{o.corr_max_displacement, o.corr_stride}));
  decoder = register_module("decoder", VsDecoder(correlation->OutputChannels(), EncoderSide(o.width),
                                                 EncoderSide(o.height), 6, o.dropout));
}

torch::Tensor VsCorrelationImpl::forward(torch::Tensor desired, torch::Tensor current) {
  return decoder->forward(correlation->forward(encoder_desired->forward(desired), encoder_current->forward(current)));
}

const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions>& VsModels() {
  static const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions> r = [] {
    Registry<std::shared_ptr<VsNetImpl>, VsNetOptions> r;
    // Options are checked before any layer is sized from them.
    auto checked = [](auto make) {
      return [make](const VsNetOptions& o) -> std::shared_ptr<VsNetImpl> {
        if (const std::string why = o.Validate(); !why.empty()) throw OptionError(why);
        return make(o);
      };
    };
    r.Add("vs1", checked([](const VsNetOptions& o) { return std::make_shared<VsDirectImpl>(o); }));
    r.Add("vs2", checked([](const VsNetOptions& o) { return std::make_shared<VsSharedEncoderImpl>(o); }));
    r.Add("vs3", checked([](const VsNetOptions& o) { return std::make_shared<VsTwoEncoderImpl>(o); }));
    r.Add("vs4", checked([](const VsNetOptions& o) { return std::make_shared<VsCorrelationImpl>(o); }));
    return r;
  }();
  return r;
}

}  // namespace graspvs
