#include "graspvs/models/grasp_net.h"

namespace graspvs {

const Registry<GraspNet, ModelOptions>& GraspModels() {
  static const Registry<GraspNet, ModelOptions> r = [] {
    Registry<GraspNet, ModelOptions> r;
    r.Add("grasp_cnn", [](const ModelOptions& o) { return GraspNet(o); });
    return r;
  }();
  return r;
}

GraspNetImpl::GraspNetImpl(const ModelOptions& o) {
  trunk = register_module("trunk", ConvTrunk(TrunkOptions{3, false}));
  const int64_t s = trunk->OutputSide(o.input_size);  // 224 -> 6
  flatten_ = 128 * s * s;
  head = register_module("head", RegressionHead(flatten_, o.Outputs(), o.dropout));
}

torch::Tensor GraspNetImpl::forward(torch::Tensor x) {
  return head->forward(trunk->forward(x).flatten(1));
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
