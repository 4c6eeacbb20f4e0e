#include "graspvs/models/grasp_net.h"

#include "graspvs/models/cells.h"

namespace graspvs {

const Registry<GraspNet, ModelOptions>& GraspModels() {
  static const Registry<GraspNet, ModelOptions> r = [] {
    Registry<GraspNet, ModelOptions> r;
    r.Add("grasp_cnn", [](const ModelOptions& o) { return GraspNet(o); });
    r.Add("grasp_fcn", [](const ModelOptions& o) { return GraspNet(o); });
    return r;
  }();
  return r;
}

GraspNetImpl::GraspNetImpl(const ModelOptions& o) {
  trunk = register_module("trunk", ConvTrunk(TrunkOptions{3, false, true, !o.CellsBeforeLastPool()}));
  const int64_t s = trunk->OutputSide(o.input_size);  // 224 -> 6
  flatten_ = 128 * s * s;
  if (o.name != "grasp_fcn") {
    head = register_module("head", RegressionHead(flatten_, o.Outputs(), o.dropout));
    return;
  }
  const std::string why = o.Validate();  // one check of the cells' count, for configs and direct builds
  TORCH_CHECK(why.empty(), "grasp_fcn: ", why);
  using torch::nn::Conv2dOptions;
  int64_t in = trunk->OutputChannels();
  for (int i = 0; i < o.head_layers; ++i) {
    cell_convs.push_back(
        register_module(CellConvName(i), torch::nn::Conv2d(Conv2dOptions(in, o.head_channels, 3).padding(1))));
    in = o.head_channels;
  }
  anchors_ = o.angle_anchors;
  cell_out = register_module("cell_out", torch::nn::Conv2d(Conv2dOptions(in, o.Outputs() / o.hypotheses, 1)));
}

torch::Tensor GraspNetImpl::forward(torch::Tensor x) {
  const torch::Tensor features = trunk->forward(x);
  return head ? head->forward(features.flatten(1)) : CellsForward(features);
}

at::Tensor CellMiddles(int64_t grid, const at::Tensor& like) {
  return (torch::arange(grid, like.options()) + 0.5) * (2.0 / grid) - 1;
}

torch::Tensor GraspNetImpl::CellsForward(const torch::Tensor& features) {
  torch::Tensor x = features;
  for (auto& conv : cell_convs) x = torch::relu(conv->forward(x));
  const torch::Tensor conv = cell_out->forward(x);  // [B, A (D + 1), G, G]
  const int64_t B = conv.size(0), G = conv.size(2), A = anchors_, D = conv.size(1) / A - 1;
  return CellsLayout(conv.view({B, A, D + 1, G, G}).permute({0, 3, 4, 1, 2}));
}

at::Tensor CellsLayout(const at::Tensor& f) {
  const int64_t B = f.size(0), G = f.size(1), A = f.size(3), D = f.size(4) - 1;
  // The cells' middles in codec units ([-1, 1] across the input); offsets in cells.
  const at::Tensor middle = CellMiddles(G, f);
  const at::Tensor x = middle.view({1, 1, G, 1}) + f.select(4, 0) * (2.0 / G);  // [B, G, G, A]: column j
  const at::Tensor y = middle.view({1, G, 1, 1}) + f.select(4, 1) * (2.0 / G);  // row i
  const at::Tensor rects = torch::cat({x.unsqueeze(4), y.unsqueeze(4), f.slice(4, 2, D)}, 4);
  return torch::cat({rects.reshape({B, G * G * A * D}), f.select(4, D).reshape({B, G * G * A})}, 1);
}

int64_t CountTrainable(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters())
    if (p.requires_grad()) n += p.numel();
  return n;
}

}  // namespace graspvs

#include "graspvs/models/catalog.h"
#include "graspvs/models/vs_nets.h"

namespace graspvs {

std::map<std::string, int64_t> TrainableParameterCounts() {
  std::map<std::string, int64_t> counts;
  // "grasp" is the contract's key for the grasp CNN (DESIGN.md: graspvs info).
  counts["grasp"] = CountTrainable(*GraspModels().Build("grasp_cnn", ModelOptions{}));
  for (const std::string& name : VsModels().Names())
    counts[name] = CountTrainable(*VsModels().Build(name, VsNetOptions{}));
  return counts;
}

int64_t PaperParameterCount(const std::string& name) {
  static const std::map<std::string, int64_t> paper = {
      {"grasp", 1548569}, {"vs1", 1549690}, {"vs2", 2906106}, {"vs3", 1850286}, {"vs4", 1533358}};
  auto it = paper.find(name);
  return it == paper.end() ? 0 : it->second;
}

}  // namespace graspvs
