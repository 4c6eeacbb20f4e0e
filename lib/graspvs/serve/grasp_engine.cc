// The grasp networks' fast inference path (see grasp_engine.h for what and why): the trunk as one
// ConvChain (serve/conv_chain.h, where the oneDNN plans and the measurements behind them are),
// then the linear head (grasp_cnn), or the cells' 3x3 convolution in the same chain and their 1x1
// convolution as one matrix product over the cells (grasp_fcn).
#include "graspvs/serve/grasp_engine.h"

#include <torch/torch.h>

#include <memory>
#include <mutex>

#include "graspvs/models/cells.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/serve/conv_chain.h"

namespace graspvs {
namespace {

class GraspEngine {
 public:
  GraspEngine(GraspNet model, const GraspEngineOptions& options) {
    torch::NoGradGuard no_grad;
    // Mirrors GraspNetImpl::forward (tests/serve/grasp_engine_test.cc checks that they agree).
    const ConvTrunkImpl& t = *model->trunk;
    TORCH_CHECK(!t.pool_after_conv3(), "grasp engine: a trunk with a pool after conv3 is not supported");
    std::vector<ConvLayer> convs = FoldTrunk(t);
    if (model->head) {
      head_ = SnapshotHead(*model->head);
    } else {  // grasp_fcn: the cells' 3x3 convolutions (ReLU) end the chain; cell_out, 1x1, is a product
      for (const auto& conv : model->cell_convs) convs.push_back(FoldConv(conv, nullptr, false));
      const torch::nn::Conv2d& out = model->cell_out;
      cells_ = {out->weight.detach().flatten(1).clone(), out->bias.detach().clone(), false};
      anchors_ = model->anchors();
    }
    convs_ = std::make_unique<ConvChain>(std::move(convs), options, "grasp engine");
  }

  at::Tensor Forward(const at::Tensor& x_in) {
    const int64_t c = convs_->in_channels();
    TORCH_CHECK(x_in.dim() == 4 && x_in.size(1) == c, "grasp engine: expected [N, ", c, ", H, W] input, got ",
                x_in.sizes());
    c10::InferenceMode inference;
    const at::Tensor x = x_in.to(at::kFloat).contiguous(at::MemoryFormat::ChannelsLast);
    const int64_t n = x.size(0), h = x.size(2), w = x.size(3);
    const auto [oc, oh, ow] = convs_->OutputShape(h, w);
    if (cells_.w.defined()) return Cells(x, n, h, w, oc, oh, ow);
    TORCH_CHECK(oc * oh * ow == head_[0].w.size(1), "grasp engine: ", oc * oh * ow,
                " features for a first linear layer of ", head_[0].w.size(1), " inputs (input ", h, "x", w, ")");
    const at::Tensor features = at::empty({n, oc * oh * ow});
    {
      std::lock_guard<std::mutex> lock(mu_);
      convs_->RunFlat(x.data_ptr<float>(), n, h, w, features.data_ptr<float>());
    }
    return RunHead(head_, features);
  }

  EngineDescription Describe(int64_t n, int64_t side) {
    std::lock_guard<std::mutex> lock(mu_);
    return {convs_->Describe(n, side, side, true), {convs_->Path(n, side, side, true)}};
  }

 private:
  // GraspNetImpl::CellsForward on the chain's channels-last map: cell_out over every cell at once,
  // then CellsLayout (models/cells.h), the module's own.
  at::Tensor Cells(const at::Tensor& x, int64_t n, int64_t h, int64_t w, int64_t oc, int64_t oh, int64_t ow) {
    TORCH_CHECK(oh == ow && oc == cells_.w.size(1), "grasp engine: a ", oh, "x", ow, "x", oc,
                " map for cells of ", cells_.w.size(1), " channels (input ", h, "x", w, ")");
    const int64_t G = oh, A = anchors_, D = cells_.w.size(0) / A - 1;
    const at::Tensor features = at::empty({n, G, G, oc});
    {
      std::lock_guard<std::mutex> lock(mu_);
      convs_->RunNhwc(x.data_ptr<float>(), n, h, w, {features.data_ptr<float>(), oc});
    }
    return CellsLayout(at::addmm(cells_.b, features.view({n * G * G, oc}), cells_.w.t()).view({n, G, G, A, D + 1}));
  }

  std::unique_ptr<ConvChain> convs_;
  std::vector<LinearLayer> head_;  // grasp_cnn
  LinearLayer cells_;              // grasp_fcn: cell_out as [A (D + 1), 128]
  int64_t anchors_ = 1;
  std::mutex mu_;
};

}  // namespace

std::function<at::Tensor(const at::Tensor&)> CompileGraspNet(GraspNet model, const GraspEngineOptions& options) {
  auto engine = std::make_shared<GraspEngine>(std::move(model), options);
  return [engine](const at::Tensor& x) { return engine->Forward(x); };
}

EngineDescription DescribeGraspEngine(GraspNet model, const GraspEngineOptions& options, int n, int side) {
  return GraspEngine(std::move(model), options).Describe(n, side);
}

}  // namespace graspvs
