// Internal to serve/: the oneDNN binding of ConvChain (conv_chain.h). A chain of convolutions
// (ReLU fused, optional 2x2 max-pool after each) as oneDNN 2.x primitives for one input shape
// and output layout: created once, weights reordered once into the primitives' layout, every
// buffer (activations, packed weights, one shared scratchpad) allocated once. Run() executes
// them in order with ~2 us of overhead per primitive.
//
// Built against libdnnl-dev's <oneapi/dnnl/dnnl.hpp> and linked to its libdnnl.so.2, the same
// file that LibTorch loads (CMakeLists.txt checks that at configure time), so the process holds
// one oneDNN. Configured with -DGRASPVS_WITH_ONEDNN=OFF, onednn_none.cc stands in: Version() is
// empty, Context::Create() returns nullptr, and ConvChain uses LibTorch's ops.
//
// Torch-free. Not for concurrent calls: a Context's stream and a Plan's buffers are one caller's.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace graspvs::onednn {

// The oneDNN this process runs, "2.6.3" (what the loaded library reports); "" when built without.
std::string Version();

// One convolution of a chain: ReLU fused, then optionally a 2x2 / stride-2 max-pool (floor).
// The weights and bias are read while the plan is built (they are copied), not after.
struct Conv {
  const float* weights = nullptr;  // [out, in, k, k] contiguous (OIHW)
  const float* bias = nullptr;     // [out]
  int64_t out_channels = 0, in_channels = 0, k = 3, stride = 1, pad = 0;
  bool pool = false;
};

// A CPU engine and a stream (a oneDNN stream is not for concurrent use: one per chain).
class Context {
 public:
  // nullptr when built without oneDNN or when no CPU engine could be made.
  static std::unique_ptr<Context> Create();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  struct Impl;

 private:
  friend class Plan;
  explicit Context(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class Plan {
 public:
  struct Shape {
    int64_t n, c, h, w;  // the input: n x h x w x c floats (channels-last)
    // The output: flattened NCHW order (0; what a linear layer takes) or channels-last with pixels
    // `pixel_stride` floats apart (>= the output channels: a channel slice of a wider map).
    int64_t pixel_stride;
  };

  // With `winograd`, stride-1 3x3 convolutions use oneDNN's Winograd where it has one (it picks
  // its own blocked layouts); otherwise direct convolutions that take the activations as they
  // come. Layers are named conv<first_layer>, conv<first_layer + 1>, ... in descriptions and
  // errors. Returns nullptr and says what failed in *why when oneDNN has no such plan.
  static std::unique_ptr<Plan> Build(Context& ctx, const std::vector<Conv>& convs, int first_layer, bool winograd,
                                     const Shape& shape, std::string* why);
  ~Plan();
  Plan(const Plan&) = delete;
  Plan& operator=(const Plan&) = delete;

  // input: the shape's n x h x w x c floats; writes the output at `out` in the shape's layout.
  // Throws std::runtime_error if a primitive fails.
  void Run(const float* input, float* out);

  // The implementation of each primitive, e.g. "conv1 brgconv:avx512_core + pool
  // jit:avx512_core, conv2 ...".
  const std::string& description() const;

  struct Impl;

 private:
  explicit Plan(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspvs::onednn
