// The VS models' fast inference path (see vs_engine.h for what and why).
#include "graspvs/serve/vs_engine.h"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <map>
#include <mutex>
#include <sstream>

#include "graspvs/models/vs_nets.h"
#include "graspvs/serve/conv_chain.h"

namespace graspvs {
namespace {

// out = [a, b] per pixel: two n x h x w x 3 batches -> one n x h x w x 6 (torch.cat on channels).
void Interleave(const float* a, const float* b, int64_t pixels, float* out) {
  at::parallel_for(0, pixels, 4096, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p) {
      const float* pa = a + 3 * p;
      const float* pb = b + 3 * p;
      float* o = out + 6 * p;
      o[0] = pa[0], o[1] = pa[1], o[2] = pa[2], o[3] = pb[0], o[4] = pb[1], o[5] = pb[2];
    }
  });
}

// Sixteen independent sums, which the compiler turns into vector registers (a single running
// sum would have to stay in order: scalar code).
__attribute__((target_clones("avx512f", "avx2", "default"))) float Dot(const float* a, const float* b, int64_t n) {
  float acc[16] = {};
  int64_t i = 0;
  for (; i + 16 <= n; i += 16)
    for (int j = 0; j < 16; ++j) acc[j] += a[i + j] * b[i + j];
  float s = 0;
  for (; i < n; ++i) s += a[i] * b[i];
  for (int j = 0; j < 16; ++j) s += acc[j];
  return s;
}

// CorrelationImpl::forward on channels-last maps: f1, f2 n x h x w x c; out n x h x w x K.
void CorrelateNhwc(const float* f1, const float* f2, int64_t n, int64_t h, int64_t w, int64_t c,
                   const CorrelationOptions& o, float* out) {
  const int64_t d = o.max_displacement, grid = 2 * (d / o.stride) + 1, k_count = grid * grid;
  const float inv_c = 1.f / static_cast<float>(c);
  at::parallel_for(0, n * h, 1, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const int64_t b = row / h, y = row % h;
      for (int64_t x = 0; x < w; ++x) {
        const float* p1 = f1 + ((b * h + y) * w + x) * c;
        float* po = out + ((b * h + y) * w + x) * k_count;
        int64_t k = 0;
        for (int64_t dy = -d; dy <= d; dy += o.stride)
          for (int64_t dx = -d; dx <= d; dx += o.stride, ++k) {
            const int64_t y2 = y + dy, x2 = x + dx;
            po[k] = (y2 < 0 || y2 >= h || x2 < 0 || x2 >= w)
                        ? 0.f
                        : Dot(p1, f2 + ((b * h + y2) * w + x2) * c, c) * inv_c;
          }
      }
    }
  });
}

// One or more decoders' conv4 (+ pool) as one chain, and their heads. Model 2's two conv4s on
// the same map become one convolution with both filter banks: its NCHW output's two channel
// halves are then the two decoders' flattened features, one after the other.
struct Decoders {
  std::unique_ptr<ConvChain> conv4;
  std::vector<std::vector<LinearLayer>> heads;
};

Decoders MakeDecoders(const std::vector<const VsDecoderImpl*>& decoders, const EngineOptions& options,
                      const std::string& name) {
  std::vector<at::Tensor> w, b;
  Decoders d;
  for (const VsDecoderImpl* dec : decoders) {
    const ConvLayer l = FoldConv(dec->conv4, nullptr, true);
    w.push_back(l.w);
    b.push_back(l.b);
    d.heads.push_back(SnapshotHead(*dec->head));
  }
  ConvLayer merged = FoldConv(decoders[0]->conv4, nullptr, true);
  merged.w = at::cat(w, 0).contiguous();
  merged.b = at::cat(b, 0).contiguous();
  d.conv4 = std::make_unique<ConvChain>(std::vector<ConvLayer>{merged}, options, name, 4);
  return d;
}

class VsEngine {
 public:
  VsEngine(std::shared_ptr<VsNetImpl> model, const EngineOptions& options) {
    torch::NoGradGuard no_grad;
    // Each branch mirrors its module's forward (tests/serve/vs_predictor_test.cc checks them).
    if (const auto* m = dynamic_cast<const VsDirectImpl*>(model.get())) {
      name_ = "vs1";
      joint_ = std::make_unique<ConvChain>(FoldTrunk(*m->trunk), options, "vs1 trunk");
      direct_head_ = SnapshotHead(*m->head);
    } else if (const auto* m = dynamic_cast<const VsSharedEncoderImpl*>(model.get())) {
      name_ = "vs2";
      joint_ = std::make_unique<ConvChain>(FoldTrunk(*m->encoder), options, "vs2 encoder");
      decoders_ = MakeDecoders({m->linear.get(), m->angular.get()}, options, "vs2 linear+angular");
    } else if (const auto* m = dynamic_cast<const VsTwoEncoderImpl*>(model.get())) {
      name_ = "vs3";
      SetEncoders(*m->encoder_desired, *m->encoder_current, options);
      decoders_ = MakeDecoders({m->decoder.get()}, options, "vs3 decoder");
    } else if (const auto* m = dynamic_cast<const VsCorrelationImpl*>(model.get())) {
      name_ = "vs4";
      SetEncoders(*m->encoder_desired, *m->encoder_current, options);
      correlation_ = m->correlation->options();
      correlate_ = true;
      decoders_ = MakeDecoders({m->decoder.get()}, options, "vs4 decoder");
    } else {
      TORCH_CHECK(false, "vs engine: no fast path for this model type");
    }
  }

  at::Tensor Forward(const at::Tensor& desired_in, const at::Tensor& current_in) {
    TORCH_CHECK(desired_in.dim() == 4 && desired_in.size(1) == 3 && desired_in.sizes() == current_in.sizes(),
                name_, " engine: expected two [N, 3, H, W] inputs of one shape, got ", desired_in.sizes(), " and ",
                current_in.sizes());
    c10::InferenceMode inference;
    const at::Tensor d = desired_in.to(at::kFloat).contiguous(at::MemoryFormat::ChannelsLast);
    const at::Tensor c = current_in.to(at::kFloat).contiguous(at::MemoryFormat::ChannelsLast);
    const int64_t n = d.size(0), h = d.size(2), w = d.size(3);
    std::lock_guard<std::mutex> lock(mu_);
    Buffers& b = ForShape(n, h, w);
    const float* pd = d.data_ptr<float>();
    const float* pc = c.data_ptr<float>();
    if (joint_) {
      Interleave(pd, pc, n * h * w, b.pair.data_ptr<float>());
      if (!decoders_.conv4) {  // Model 1: the trunk goes all the way to the features
        joint_->RunFlat(b.pair.data_ptr<float>(), n, h, w, b.features.data_ptr<float>());
        return RunHead(direct_head_, b.features);
      }
      joint_->RunNhwc(b.pair.data_ptr<float>(), n, h, w, {b.map.data_ptr<float>(), 96});
    } else if (!correlate_) {  // Model 3: each encoder fills its channel half of one map
      float* map = b.map.data_ptr<float>();
      encoder_desired_->RunNhwc(pd, n, h, w, {map, 192});
      encoder_current_->RunNhwc(pc, n, h, w, {map + 96, 192});
    } else {  // Model 4
      float* f1 = b.map.data_ptr<float>();
      float* f2 = f1 + n * b.eh * b.ew * 96;
      encoder_desired_->RunNhwc(pd, n, h, w, {f1, 96});
      encoder_current_->RunNhwc(pc, n, h, w, {f2, 96});
      CorrelateNhwc(f1, f2, n, b.eh, b.ew, 96, correlation_, b.corr.data_ptr<float>());
    }
    const at::Tensor& mid = correlate_ ? b.corr : b.map;
    decoders_.conv4->RunFlat(mid.data_ptr<float>(), n, b.eh, b.ew, b.features.data_ptr<float>());
    const int64_t parts = static_cast<int64_t>(decoders_.heads.size());
    const at::Tensor f = b.features.view({n, parts, -1});
    std::vector<at::Tensor> v;
    for (int64_t i = 0; i < parts; ++i) v.push_back(RunHead(decoders_.heads[i], f.select(1, i).contiguous()));
    return parts == 1 ? v[0] : at::cat(v, 1);
  }

  EngineDescription Describe(int64_t n, int64_t h, int64_t w) {
    std::lock_guard<std::mutex> lock(mu_);
    const Buffers& b = ForShape(n, h, w);
    EngineDescription d;
    std::ostringstream s;
    if (joint_) {
      const bool flat = !decoders_.conv4;
      s << name_ << (flat ? " trunk: " : " encoder: ") << joint_->Describe(n, h, w, flat);
      d.paths.push_back(joint_->Path(n, h, w, flat));
    } else {
      // The two encoders are built alike; the text names the first, the paths are both.
      s << name_ << " encoders: " << encoder_desired_->Describe(n, h, w, false);
      d.paths.push_back(encoder_desired_->Path(n, h, w, false));
      d.paths.push_back(encoder_current_->Path(n, h, w, false));
      if (correlate_)
        s << "; correlation +-" << correlation_.max_displacement << " step " << correlation_.stride
          << " (vectorised loops)";
    }
    if (decoders_.conv4) {
      s << "; decoder: " << decoders_.conv4->Describe(n, b.eh, b.ew, true);
      d.paths.push_back(decoders_.conv4->Path(n, b.eh, b.ew, true));
    }
    d.text = s.str();
    return d;
  }

 private:
  // Per input shape: the intermediate maps, allocated once.
  struct Buffers {
    int64_t eh = 0, ew = 0;  // the encoders' output map (20x11 at 640x360, as h x w: 11, 20)
    at::Tensor pair, map, corr, features;
  };

  void SetEncoders(const ConvTrunkImpl& d, const ConvTrunkImpl& c, const EngineOptions& options) {
    encoder_desired_ = std::make_unique<ConvChain>(FoldTrunk(d), options, name_ + " encoder_desired");
    encoder_current_ = std::make_unique<ConvChain>(FoldTrunk(c), options, name_ + " encoder_current");
  }

  Buffers& ForShape(int64_t n, int64_t h, int64_t w) {
    Buffers& b = buffers_[{n, h, w}];
    if (b.features.defined()) return b;
    const ConvChain& front = joint_ ? *joint_ : *encoder_desired_;
    const auto [ec, eh, ew] = front.OutputShape(h, w);
    TORCH_CHECK(eh > 0 && ew > 0, name_, " engine: a ", w, "x", h, " input is too small");
    b.eh = eh;
    b.ew = ew;
    int64_t features = ec * eh * ew;  // Model 1
    int64_t head_in = direct_head_.empty() ? 0 : direct_head_[0].w.size(1);
    if (joint_) b.pair = at::empty({n * h * w * 6});
    if (decoders_.conv4) {
      b.map = at::empty({n * eh * ew * 2 * 96});  // 96 (Model 2) or 2 x 96 channels
      if (correlate_) b.corr = at::empty({n * eh * ew * decoders_.conv4->in_channels()});
      const auto [dc, dh, dw] = decoders_.conv4->OutputShape(eh, ew);
      features = dc * dh * dw;
      head_in = static_cast<int64_t>(decoders_.heads.size()) * decoders_.heads[0][0].w.size(1);
    }
    TORCH_CHECK(features == head_in, name_, " engine: a ", w, "x", h, " input gives ", features,
                " features for heads of ", head_in, " inputs (the model was built for another size)");
    b.features = at::empty({n, features});
    return b;
  }

  std::string name_;
  std::unique_ptr<ConvChain> joint_;                              // vs1, vs2: on the 6-channel pair
  std::unique_ptr<ConvChain> encoder_desired_, encoder_current_;  // vs3, vs4
  std::vector<LinearLayer> direct_head_;                          // vs1
  Decoders decoders_;                                             // vs2, vs3, vs4
  bool correlate_ = false;
  CorrelationOptions correlation_;
  std::mutex mu_;
  std::map<std::array<int64_t, 3>, Buffers> buffers_;
};

}  // namespace

std::function<at::Tensor(const at::Tensor&, const at::Tensor&)> CompileVsNet(std::shared_ptr<VsNetImpl> model,
                                                                             const EngineOptions& options) {
  auto engine = std::make_shared<VsEngine>(std::move(model), options);
  return [engine](const at::Tensor& d, const at::Tensor& c) { return engine->Forward(d, c); };
}

EngineDescription DescribeVsEngine(std::shared_ptr<VsNetImpl> model, const EngineOptions& options, int n,
                                   int width, int height) {
  return VsEngine(std::move(model), options).Describe(n, height, width);
}

}  // namespace graspvs
