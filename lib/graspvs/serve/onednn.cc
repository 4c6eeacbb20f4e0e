// The oneDNN binding of ConvChain (see onednn.h for what and why), on oneDNN 2.x's C++ API.
#include "graspvs/serve/onednn.h"

#include <algorithm>
#include <cstring>
#include <oneapi/dnnl/dnnl.hpp>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

// Operation descriptors (convolution_forward::desc, pooling_v2_forward::desc) are oneDNN 2.x;
// 3.0 removed them. Debian 12 ships 2.6.3, the version its LibTorch is built with.
static_assert(DNNL_VERSION_MAJOR == 2, "serve/onednn.cc is written for oneDNN 2.x");

namespace graspvs::onednn {

using dnnl::algorithm;
using dnnl::memory;
using dnnl::prop_kind;
using dt = memory::data_type;
using tag = memory::format_tag;

std::string Version() {
  const dnnl_version_t* v = dnnl::version();
  return std::to_string(v->major) + "." + std::to_string(v->minor) + "." + std::to_string(v->patch);
}

struct Context::Impl {
  dnnl::engine engine;
  dnnl::stream stream;
};

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;

std::unique_ptr<Context> Context::Create() {
  try {
    auto impl = std::make_unique<Impl>();
    impl->engine = dnnl::engine(dnnl::engine::kind::cpu, 0);
    impl->stream = dnnl::stream(impl->engine);
    return std::unique_ptr<Context>(new Context(std::move(impl)));
  } catch (const dnnl::error&) {
    return nullptr;
  }
}

struct Plan::Impl {
  struct Step {
    dnnl::primitive prim;
    std::unordered_map<int, memory> args;
    memory::desc scratchpad;  // zero (size 0) when the primitive needs none
  };

  explicit Impl(Context::Impl& c) : ctx(c) {
    dnnl::post_ops relu;
    relu.append_eltwise(1.f, algorithm::eltwise_relu, 0.f, 0.f);
    relu_attr.set_post_ops(relu);
    // The scratchpads are ours (one buffer for all): nothing is allocated per run.
    relu_attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    plain_attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  }

  // Input n x h x w x c (channels-last); returns "" or what failed (dnnl::error for the rest).
  std::string Build(const std::vector<Conv>& convs, int first_layer, bool winograd, const Shape& shape,
                    std::string& stage);
  void AddStep(const dnnl::primitive& p, const dnnl::primitive_desc_base& pd, std::unordered_map<int, memory> args) {
    steps.push_back({p, std::move(args), pd.scratchpad_desc()});
  }

  Context::Impl& ctx;
  dnnl::primitive_attr relu_attr, plain_attr;  // fused ReLU; neither: both with a user scratchpad
  std::vector<Step> steps;
  memory input, output;  // their data handles are the caller's, set per run
  memory scratchpad;     // shared by the primitives (they run one after another)
  std::string description;
};

std::string Plan::Impl::Build(const std::vector<Conv>& convs, int first_layer, bool winograd, const Shape& shape,
                              std::string& stage) {
  const dnnl::engine& engine = ctx.engine;
  int64_t n = shape.n, c = shape.c, h = shape.h, w = shape.w;
  stage = "input";
  memory::desc cur({n, c, h, w}, dt::f32, tag::nhwc);
  memory cur_mem = input = memory(cur, engine, nullptr);
  std::ostringstream what;
  for (size_t i = 0; i < convs.size(); ++i) {
    const Conv& l = convs[i];
    const std::string layer = "conv" + std::to_string(first_layer + i);
    stage = layer;
    const int64_t oc = l.out_channels;
    const int64_t oh = (h + 2 * l.pad - l.k) / l.stride + 1, ow = (w + 2 * l.pad - l.k) / l.stride + 1;
    if (l.in_channels != c) return layer + " takes " + std::to_string(l.in_channels) + " channels, not " + std::to_string(c);
    const memory::dims wdims = {oc, c, l.k, l.k}, strides = {l.stride, l.stride}, pads = {l.pad, l.pad};
    const memory::desc w_any(wdims, dt::f32, tag::any);
    const memory::desc src_any({n, c, h, w}, dt::f32, tag::any);
    const memory::desc dst_any({n, oc, oh, ow}, dt::f32, tag::any);
    const memory::desc bias_md({oc}, dt::f32, tag::x);
    // Winograd (stride-1 3x3) picks its own blocked layouts; the direct convolution takes the
    // activations as they come, so that no reorder is needed between layers.
    std::vector<std::pair<algorithm, memory::desc>> tries;
    if (winograd && l.stride == 1 && l.k == 3) tries.push_back({algorithm::convolution_winograd, src_any});
    tries.push_back({algorithm::convolution_direct, cur});
    tries.push_back({algorithm::convolution_direct, src_any});
    dnnl::convolution_forward::primitive_desc pd;
    for (const auto& [alg, src] : tries) {
      try {
        const dnnl::convolution_forward::desc d(prop_kind::forward_inference, alg, src, w_any, bias_md, dst_any,
                                                strides, pads, pads);
        pd = dnnl::convolution_forward::primitive_desc(d, relu_attr, engine, /*allow_empty=*/true);
      } catch (const dnnl::error&) {
        pd = {};  // this algorithm or layout is not offered here: try the next
      }
      if (pd) break;
    }
    if (!pd) return "no convolution for " + layer;
    if (pd.src_desc() != cur) {
      stage = "reorder before " + layer;
      memory m(pd.src_desc(), engine);
      const dnnl::reorder::primitive_desc rpd(engine, cur, engine, pd.src_desc(), plain_attr);
      AddStep(dnnl::reorder(rpd), rpd, {{DNNL_ARG_SRC, cur_mem}, {DNNL_ARG_DST, m}});
      cur_mem = m;
    }
    // Weights: OIHW floats -> the primitive's layout, once; the bias copied.
    stage = "weights for " + layer;
    memory w_mem(pd.weights_desc(), engine);
    memory w_user(memory::desc(wdims, dt::f32, tag::oihw), engine, const_cast<float*>(l.weights));
    dnnl::reorder(w_user, w_mem).execute(ctx.stream, w_user, w_mem);
    ctx.stream.wait();
    memory b_mem(bias_md, engine);
    std::memcpy(b_mem.get_data_handle(), l.bias, oc * sizeof(float));
    stage = layer;
    memory dst_mem(pd.dst_desc(), engine);
    AddStep(dnnl::convolution_forward(pd), pd,
            {{DNNL_ARG_SRC, cur_mem}, {DNNL_ARG_WEIGHTS, w_mem}, {DNNL_ARG_BIAS, b_mem}, {DNNL_ARG_DST, dst_mem}});
    what << (i == 0 ? "" : ", ") << layer << " " << pd.impl_info_str();
    cur = pd.dst_desc();
    cur_mem = dst_mem;
    c = oc;
    h = oh;
    w = ow;
    if (l.pool) {
      stage = "pool after " + layer;
      const memory::desc pool_any({n, c, h / 2, w / 2}, dt::f32, tag::any);
      const dnnl::pooling_v2_forward::desc d(prop_kind::forward_inference, algorithm::pooling_max, cur, pool_any,
                                             {2, 2}, {2, 2}, {0, 0}, {0, 0}, {0, 0});
      const dnnl::pooling_v2_forward::primitive_desc ppd(d, plain_attr, engine, /*allow_empty=*/true);
      if (!ppd) return "no pooling after " + layer;
      memory pmem(ppd.dst_desc(), engine);
      AddStep(dnnl::pooling_v2_forward(ppd), ppd, {{DNNL_ARG_SRC, cur_mem}, {DNNL_ARG_DST, pmem}});
      what << " + pool " << ppd.impl_info_str();
      cur = ppd.dst_desc();
      cur_mem = pmem;
      h /= 2;
      w /= 2;
    }
  }
  // The output where the caller wants it: flattened NCHW (as a linear layer expects it) or
  // channels-last, possibly into a channel slice of a wider map. The data pointer comes per run.
  stage = "final reorder";
  const int64_t px = shape.pixel_stride;
  const memory::desc out_md({n, c, h, w}, dt::f32,
                            px == 0 ? memory::dims{c * h * w, h * w, w, 1} : memory::dims{h * w * px, 1, w * px, px});
  output = memory(out_md, engine, nullptr);
  const dnnl::reorder::primitive_desc rpd(engine, cur, engine, out_md, plain_attr);
  AddStep(dnnl::reorder(rpd), rpd, {{DNNL_ARG_SRC, cur_mem}, {DNNL_ARG_DST, output}});
  // One scratchpad buffer, as large as the largest, shared by the primitives.
  stage = "scratchpad";
  size_t bytes = 0;
  for (const Step& s : steps) bytes = std::max(bytes, s.scratchpad.get_size());
  if (bytes > 0) {
    scratchpad = memory(memory::desc({static_cast<int64_t>(bytes)}, dt::u8, tag::x), engine);
    for (Step& s : steps)
      if (s.scratchpad.get_size() > 0)
        s.args.insert({DNNL_ARG_SCRATCHPAD, memory(s.scratchpad, engine, scratchpad.get_data_handle())});
  }
  description = what.str();
  return "";
}

Plan::Plan(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Plan::~Plan() = default;

std::unique_ptr<Plan> Plan::Build(Context& ctx, const std::vector<Conv>& convs, int first_layer, bool winograd,
                                  const Shape& shape, std::string* why) {
  std::unique_ptr<Impl> impl;
  std::string stage = "attributes", failed;
  try {
    impl = std::make_unique<Impl>(*ctx.impl_);
    failed = impl->Build(convs, first_layer, winograd, shape, stage);
  } catch (const dnnl::error& e) {
    failed = stage + ": " + e.what();
  }
  if (!failed.empty()) {
    if (why) *why = failed;
    return nullptr;
  }
  return std::unique_ptr<Plan>(new Plan(std::move(impl)));
}

void Plan::Run(const float* input, float* out) {
  try {
    impl_->input.set_data_handle(const_cast<float*>(input));
    impl_->output.set_data_handle(out);
    for (const Impl::Step& s : impl_->steps) s.prim.execute(impl_->ctx.stream, s.args);
    impl_->ctx.stream.wait();
  } catch (const dnnl::error& e) {
    throw std::runtime_error(std::string("oneDNN: a primitive failed: ") + e.what());
  }
}

const std::string& Plan::description() const { return impl_->description; }

}  // namespace graspvs::onednn
