// The convolution chains of the fast inference paths (see conv_chain.h for what and why).
//
// Layout of this file:
//   1. the network as data: folded convolutions, linear layers, the head
//   2. the fallback convolution chain on LibTorch's prepacked mkldnn ops
//   3. ConvChain: shapes -> plans (oneDNN's, serve/onednn.h: Winograd at 1 thread, direct at more; else the
//      fallback)
//
// Why oneDNN directly (serve/onednn.h): through LibTorch (torch::mkldnn_convolution,
// mkldnn_prepacked::conv2d_run, what TorchScript's optimize_for_inference uses) every convolution
// call creates a oneDNN primitive descriptor, allocates its output and scratchpad and runs as
// forward_training: ~25 us per call here even for an empty convolution, ~0.2 ms per forward at 2
// threads. Primitives created once per input shape run with ~2 us of overhead, and oneDNN also
// offers Winograd, which LibTorch never selects. Measured here on the grasp CNN (AMD EPYC, AVX-512, batch 1, medians of
// interleaved runs): 2 threads: plain module 8.2 ms, this path on LibTorch's prepacked ops
// 0.76 ms, on oneDNN primitives 0.60 ms (direct convolutions; Winograd 0.63); 1 thread: 0.87 ms
// (Winograd: its convolutions take 0.77 ms, direct ones 0.90). PyTorch 1.13 on the same machine,
// 2 threads: eager 6.8 ms, TorchScript optimize_for_inference 1.15 ms (scripts/bench/grasp.sh).
//
// Tried and dropped: an AVX-512 conv1 + ReLU + max-pool kernel (saves conv1's 1.6 MB output;
// 125 vs 170 us alone, but within noise of oneDNN's conv1 + pool end to end); prepacked weights
// with NCHW instead of channels-last layout (a weight reorder per call); for the batch-1 linear
// layers sgemm (addmm, 0.26 ms) and LibTorch's mkldnn_linear (0.45 ms) against sgemv (0.07 ms).
#include "graspvs/serve/conv_chain.h"

#include <ATen/Parallel.h>
#include <ATen/core/dispatch/Dispatcher.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <sstream>

#include "graspvs/serve/onednn.h"

namespace graspvs {

// ---------------------------------------------------------------------------------------------
// 1. The network as data.

static int64_t Square(const torch::ExpandingArray<2>& a, const char* what) {
  TORCH_CHECK(a->at(0) == a->at(1), "fast path: non-square ", what, " is not supported");
  return a->at(0);
}

// Folds an eval-mode batch norm (running statistics) into the convolution, in double.
ConvLayer FoldConv(const torch::nn::Conv2d& conv, const torch::nn::BatchNorm2d& bn, bool pool) {
  const auto& o = conv->options;
  TORCH_CHECK(o.groups() == 1 && Square(o.dilation(), "dilation") == 1,
              "fast path: only plain convolutions are supported");
  TORCH_CHECK(c10::get_if<torch::enumtype::kZeros>(&o.padding_mode()),
              "fast path: only zero padding is supported");
  const auto* pad = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
  TORCH_CHECK(pad, "fast path: padding must be given as numbers");
  ConvLayer l;
  l.k = Square(o.kernel_size(), "kernel");
  l.stride = Square(o.stride(), "stride");
  l.pad = Square(*pad, "padding");
  l.pool = pool;
  at::Tensor w = conv->weight.detach().to(at::kDouble);
  at::Tensor b = conv->bias.defined() ? conv->bias.detach().to(at::kDouble)
                                      : at::zeros({w.size(0)}, w.options());
  if (bn) {
    TORCH_CHECK(bn->running_mean.defined() && bn->running_var.defined(),
                "fast path: batch norm without running statistics");
    at::Tensor scale = (bn->running_var.detach().to(at::kDouble) + bn->options.eps()).rsqrt();
    at::Tensor shift = -bn->running_mean.detach().to(at::kDouble) * scale;
    if (bn->options.affine()) {
      const at::Tensor gamma = bn->weight.detach().to(at::kDouble);
      scale = scale * gamma;
      shift = shift * gamma + bn->bias.detach().to(at::kDouble);
    }
    w = w * scale.view({-1, 1, 1, 1});
    b = b * scale + shift;
  }
  l.w = w.to(at::kFloat).contiguous();
  l.b = b.to(at::kFloat).contiguous();
  return l;
}

LinearLayer SnapshotLinear(const torch::nn::Linear& lin, bool relu) {
  LinearLayer l;
  l.w = lin->weight.detach().to(at::kFloat).contiguous().clone();
  l.b = lin->bias.defined() ? lin->bias.detach().to(at::kFloat).clone()
                            : at::zeros({l.w.size(0)}, l.w.options());
  l.relu = relu;
  return l;
}

int64_t ConvOut(int64_t s, const ConvLayer& l) { return (s + 2 * l.pad - l.k) / l.stride + 1; }

std::vector<LinearLayer> SnapshotHead(const RegressionHeadImpl& h) {
  return {SnapshotLinear(h.fc1, true), SnapshotLinear(h.fc2, true), SnapshotLinear(h.out, false)};
}

std::vector<ConvLayer> FoldTrunk(const ConvTrunkImpl& t) {
  std::vector<ConvLayer> convs = {FoldConv(t.conv1, t.bn1, true), FoldConv(t.conv2, t.bn2, true),
                                  FoldConv(t.conv3, t.bn3, t.pool_after_conv3())};
  if (t.conv4) convs.push_back(FoldConv(t.conv4, nullptr, t.last_pool()));
  return convs;
}

at::Tensor RunHead(const std::vector<LinearLayer>& head, const at::Tensor& features) {
  at::Tensor y = features;
  for (const LinearLayer& l : head) {
    // Batch 1: a BLAS matrix-vector product (sgemm with M = 1 costs 4x more here).
    y = y.size(0) == 1 ? at::addmv(l.b, l.w, y[0]).unsqueeze(0) : at::addmm(l.b, y, l.w.t());
    if (l.relu) y.relu_();
  }
  return y;
}

namespace {

// ---------------------------------------------------------------------------------------------
// 2. Fallback convolution stack: LibTorch's prepacked mkldnn convolutions (ReLU fused), the ops
// torch.jit.optimize_for_inference uses, called through the dispatcher; channels-last throughout.

class AtenConvs {
 public:
  AtenConvs(const std::vector<ConvLayer>& convs, int64_t n, int64_t c, int64_t h, int64_t w) {
    static const bool have = c10::Dispatcher::singleton().findSchema({"mkldnn_prepacked::conv2d_prepack", ""}).has_value();
    prepacked_ = have;
    for (const ConvLayer& l : convs) {
      Layer a{l, {}, l.w.contiguous(at::MemoryFormat::ChannelsLast)};
      if (prepacked_) {
        static const c10::OperatorHandle prepack =
            c10::Dispatcher::singleton().findSchemaOrThrow("mkldnn_prepacked::conv2d_prepack", "");
        // Channels-last weights: the packed layout is then chosen for channels-last activations.
        std::vector<c10::IValue> stack{a.w_cl, c10::optional<at::Tensor>(l.b),
                                       std::vector<int64_t>{l.stride, l.stride}, std::vector<int64_t>{l.pad, l.pad},
                                       std::vector<int64_t>{1, 1}, int64_t{1}, std::vector<int64_t>{n, c, h, w},
                                       std::string("relu")};
        prepack.callBoxed(&stack);
        a.packed = std::move(stack[0]);
      }
      layers_.push_back(std::move(a));
      c = l.w.size(0);
      h = ConvOut(h, l) / (l.pool ? 2 : 1);
      w = ConvOut(w, l) / (l.pool ? 2 : 1);
    }
  }
  // x: channels-last input; returns the last map [n, c, h, w] (channels-last memory).
  at::Tensor Run(at::Tensor x) const {
    for (size_t i = 0; i < layers_.size(); ++i) {
      const Layer& a = layers_[i];
      if (prepacked_) {
        static const c10::OperatorHandle run =
            c10::Dispatcher::singleton().findSchemaOrThrow("mkldnn_prepacked::conv2d_run", "");
        std::vector<c10::IValue> stack{x, a.packed};
        run.callBoxed(&stack);
        x = std::move(stack[0]).toTensor();
      } else {
        x = at::conv2d(x, a.w_cl, a.l.b, {a.l.stride, a.l.stride}, {a.l.pad, a.l.pad}).relu_();
      }
      if (a.l.pool) x = at::max_pool2d(x, {2, 2});
    }
    return x;
  }
  bool prepacked() const { return prepacked_; }

 private:
  struct Layer {
    ConvLayer l;
    c10::IValue packed;
    at::Tensor w_cl;
  };
  std::vector<Layer> layers_;
  bool prepacked_ = false;
};

// The chain as the binding takes it (pointers into `convs`, which it copies from while building).
std::vector<onednn::Conv> OneDnnConvs(const std::vector<ConvLayer>& convs) {
  std::vector<onednn::Conv> out;
  for (const ConvLayer& l : convs)
    out.push_back({l.w.data_ptr<float>(), l.b.data_ptr<float>(), l.w.size(0), l.w.size(1), l.k, l.stride, l.pad,
                   l.pool});
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 3. ConvChain.

struct ConvChain::Shape {
  std::unique_ptr<onednn::Plan> plan;  // or
  std::unique_ptr<AtenConvs> aten;     // when no plan could be built
  std::string note;                    // how the plan was chosen, or why there is none
};

ConvChain::ConvChain(std::vector<ConvLayer> convs, const EngineOptions& options, std::string name, int first_layer)
    : convs_(std::move(convs)), options_(options), name_(std::move(name)), first_layer_(first_layer) {
  TORCH_CHECK(!convs_.empty(), name_, ": a chain needs at least one convolution");
  if (options.onednn) {
    dnnl_ = onednn::Context::Create();
    if (!dnnl_ && !onednn::Version().empty())
      spdlog::warn("{}: no oneDNN CPU engine; using LibTorch's ops", name_);
  }
}

ConvChain::~ConvChain() = default;

std::array<int64_t, 3> ConvChain::OutputShape(int64_t h, int64_t w) const {
  for (const ConvLayer& l : convs_) {
    h = ConvOut(h, l) / (l.pool ? 2 : 1);
    w = ConvOut(w, l) / (l.pool ? 2 : 1);
  }
  return {convs_.back().w.size(0), h, w};
}

ConvChain::Shape& ConvChain::ForShape(int64_t n, int64_t h, int64_t w, int64_t pixel_stride) {
  std::unique_ptr<Shape>& slot = shapes_[{n, h, w, pixel_stride}];
  if (slot) return *slot;
  slot = std::make_unique<Shape>();
  Shape& s = *slot;
  const auto [oc, oh, ow] = OutputShape(h, w);
  TORCH_CHECK(oh > 0 && ow > 0, name_, ": a ", h, "x", w, " input leaves no output");
  TORCH_CHECK(pixel_stride == 0 || pixel_stride >= oc, name_, ": pixel stride ", pixel_stride, " < ", oc,
              " channels");
  if (dnnl_) {
    using W = EngineOptions::Winograd;
    // kAuto decides by a rule, not by a timing race, so that two predictors (and two runs) with
    // the same thread count compute the same bits: Winograd at 1 thread, direct at more (what
    // timing both showed on the grasp CNN here: Winograd 0.77 against 0.90 ms at 1 thread, direct
    // 0.60 against 0.63 ms at 2). The other is the fallback when the first cannot be built.
    const bool prefer = options_.winograd == W::kOn || (options_.winograd == W::kAuto && at::get_num_threads() == 1);
    std::vector<bool> winograd = {prefer};
    if (options_.winograd == W::kAuto) winograd.push_back(!prefer);
    const std::vector<onednn::Conv> convs = OneDnnConvs(convs_);
    std::vector<std::unique_ptr<onednn::Plan>> plans;
    for (bool wino : winograd) {
      if (!plans.empty()) break;  // the preferred plan was built: no fallback needed
      std::string why;
      auto plan = onednn::Plan::Build(*dnnl_, convs, first_layer_, wino, {n, in_channels(), h, w, pixel_stride}, &why);
      if (plan)
        plans.push_back(std::move(plan));
      else
        s.note = why;
    }
    if (!plans.empty()) {
      s.plan = std::move(plans.front());  // the preferred one if it could be built
      spdlog::debug("{}: {}x{}x{}: {}{}", name_, n, h, w, s.plan->description(), s.note);
      return s;
    }
    spdlog::warn("{}: no oneDNN plan for {}x{}x{} ({}); using LibTorch's ops", name_, n, h, w, s.note);
  }
  s.aten = std::make_unique<AtenConvs>(convs_, n, in_channels(), h, w);
  return s;
}

void ConvChain::Run(const float* input, int64_t n, int64_t h, int64_t w, float* out, int64_t pixel_stride) {
  Shape& s = ForShape(n, h, w, pixel_stride);
  if (s.plan) {
    s.plan->Run(input, out);
    return;
  }
  const at::Tensor x = at::from_blob(const_cast<float*>(input), {n, h, w, in_channels()}).permute({0, 3, 1, 2});
  const at::Tensor y = s.aten->Run(x);
  const int64_t c = y.size(1), oh = y.size(2), ow = y.size(3);
  if (pixel_stride == 0)
    at::from_blob(out, {n, c, oh, ow}).copy_(y);
  else
    at::from_blob(out, {n, c, oh, ow}, {oh * ow * pixel_stride, 1, ow * pixel_stride, pixel_stride}).copy_(y);
}

void ConvChain::RunFlat(const float* input, int64_t n, int64_t h, int64_t w, float* out) {
  Run(input, n, h, w, out, 0);
}

void ConvChain::RunNhwc(const float* input, int64_t n, int64_t h, int64_t w, NhwcOut out) {
  Run(input, n, h, w, out.data, out.pixel_stride);
}

std::string ConvChain::Describe(int64_t n, int64_t h, int64_t w, bool flat) {
  const Shape& s = ForShape(n, h, w, flat ? 0 : OutputShape(h, w)[0]);
  if (s.plan) return "oneDNN " + onednn::Version() + ": " + s.plan->description() + s.note;
  const std::string why = !options_.onednn          ? "off"
                          : onednn::Version().empty() ? "built without oneDNN"
                          : !dnnl_                    ? "no CPU engine"
                                                      : s.note;
  return std::string(s.aten->prepacked() ? "LibTorch prepacked mkldnn convolutions" : "LibTorch conv2d") +
         " (oneDNN plan: " + why + ")";
}

ConvPath ConvChain::Path(int64_t n, int64_t h, int64_t w, bool flat) {
  const Shape& s = ForShape(n, h, w, flat ? 0 : OutputShape(h, w)[0]);
  return s.plan ? ConvPath::kOneDnn : s.aten->prepacked() ? ConvPath::kLibTorchPrepacked : ConvPath::kLibTorchConv2d;
}

}  // namespace graspvs
