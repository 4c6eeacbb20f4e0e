// Internal to serve/: the pieces the grasp and VS fast paths are built from (grasp_engine.h,
// vs_engine.h say what each path runs and how exact it is).
//  - ConvLayer / LinearLayer: a trained module's layers as plain tensors, batch norm folded in;
//  - ConvChain: a chain of convolutions (ReLU fused, optional 2x2 max-pool after each) for this
//    CPU: oneDNN primitives created once per input shape (serve/onednn.h, on the libdnnl.so.2
//    LibTorch loads), prepacked weights, buffers allocated once, Winograd at 1 thread and direct
//    convolutions at more (a rule: the same bits every run); with options.onednn off, in a build without oneDNN, or where oneDNN has no plan
//    for a shape, LibTorch's prepacked mkldnn ops (torch.jit's optimize_for_inference ones). It reads a channels-last batch and writes its output either
//    flattened in NCHW order (what a linear layer takes) or channels-last into a caller's buffer,
//    possibly into a channel slice of a wider map (how Model 3 concatenates for free);
//  - RunHead: the fully connected layers, BLAS matrix-vector products at batch 1.
#pragma once

#include <ATen/core/Tensor.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graspvs/models/trunk.h"
#include "graspvs/serve/engine_options.h"

namespace graspvs {

namespace onednn {
class Context;
}  // namespace onednn

struct ConvLayer {
  at::Tensor w;  // [O, I, k, k] float, contiguous (OIHW), batch norm folded in
  at::Tensor b;  // [O]
  int64_t k = 3, stride = 1, pad = 0;
  bool pool = false;  // a 2x2 / stride-2 max-pool (floor) follows the ReLU
};

struct LinearLayer {
  at::Tensor w;  // [out, in] contiguous
  at::Tensor b;  // [out]
  bool relu = false;
};

// Folds an eval-mode batch norm (running statistics; none if `bn` is empty) into the
// convolution, in double. A copy: later changes to the module are not seen.
ConvLayer FoldConv(const torch::nn::Conv2d& conv, const torch::nn::BatchNorm2d& bn, bool pool);
LinearLayer SnapshotLinear(const torch::nn::Linear& lin, bool relu);
// The regression head (FC + ReLU, FC + ReLU, linear out).
std::vector<LinearLayer> SnapshotHead(const RegressionHeadImpl& head);
// conv1..conv3 (+ conv4 when the trunk has one) of a trunk, pools as its forward has them.
std::vector<ConvLayer> FoldTrunk(const ConvTrunkImpl& trunk);
int64_t ConvOut(int64_t s, const ConvLayer& l);

// [n, features] -> [n, outputs] through the layers (dropout is the identity at inference).
at::Tensor RunHead(const std::vector<LinearLayer>& head, const at::Tensor& features);

// The channels-last layout a chain writes: pixels `pixel_stride` floats apart (>= the chain's
// output channels), so that two chains can fill the two channel halves of one map.
struct NhwcOut {
  float* data;
  int64_t pixel_stride;
};

class ConvChain {
 public:
  // `name` prefixes log lines and errors ("vs3 encoder_desired"); descriptions number the
  // layers from conv<first_layer>.
  ConvChain(std::vector<ConvLayer> convs, const EngineOptions& options, std::string name, int first_layer = 1);
  ~ConvChain();
  ConvChain(const ConvChain&) = delete;
  ConvChain& operator=(const ConvChain&) = delete;

  int64_t in_channels() const { return convs_.front().w.size(1); }
  // {channels, height, width} of the output for an h x w input.
  std::array<int64_t, 3> OutputShape(int64_t h, int64_t w) const;

  // input: n x h x w x in_channels() floats. Not for concurrent calls (the plans own buffers).
  void RunFlat(const float* input, int64_t n, int64_t h, int64_t w, float* out);  // [n, c*oh*ow], NCHW order
  void RunNhwc(const float* input, int64_t n, int64_t h, int64_t w, NhwcOut out);

  // What runs for this shape and output layout (builds and times the plan if not yet done):
  // in words, and as which path.
  std::string Describe(int64_t n, int64_t h, int64_t w, bool flat);
  ConvPath Path(int64_t n, int64_t h, int64_t w, bool flat);

 private:
  struct Shape;
  Shape& ForShape(int64_t n, int64_t h, int64_t w, int64_t pixel_stride);
  void Run(const float* input, int64_t n, int64_t h, int64_t w, float* out, int64_t pixel_stride);

  std::vector<ConvLayer> convs_;
  EngineOptions options_;
  std::string name_;
  int first_layer_ = 1;
  std::unique_ptr<onednn::Context> dnnl_;  // oneDNN engine and stream; none: LibTorch's ops
  std::map<std::array<int64_t, 4>, std::unique_ptr<Shape>> shapes_;  // (n, h, w, pixel_stride; 0 flat)
};

}  // namespace graspvs
