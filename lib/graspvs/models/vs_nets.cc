#include "graspvs/models/vs_nets.h"

#include <torch/torch.h>

namespace graspvs {

VsDirectImpl::VsDirectImpl(const VsNetOptions& o) {
  trunk = register_module("trunk", ConvTrunk(TrunkOptions{6, true}));
  flatten_ = 128 * trunk->OutputSide(o.width) * trunk->OutputSide(o.height);
  head = register_module("head", RegressionHead(flatten_, 6, o.dropout));
}

torch::Tensor VsDirectImpl::forward(torch::Tensor desired, torch::Tensor current) {
  return head->forward(trunk->forward(torch::cat({desired, current}, 1)).flatten(1));
}

const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions>& VsModels() {
  static const Registry<std::shared_ptr<VsNetImpl>, VsNetOptions> r = [] {
    Registry<std::shared_ptr<VsNetImpl>, VsNetOptions> r;
    r.Add("vs1", [](const VsNetOptions& o) { return std::make_shared<VsDirectImpl>(o); });
    return r;
  }();
  return r;
}

}  // namespace graspvs
