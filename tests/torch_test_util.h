// Helpers for the LibTorch tests (graspvs_torch_tests only; test_util.h is the torch-free part).
#pragma once

#include <torch/torch.h>

#include <string>

namespace graspvs::test {

// Makes a network's batch norms do something (running statistics and affine parameters far from
// the 0/1 defaults) and scales its output layers ("head.out") so that its outputs are O(1):
// a model on which a wrong layer, a wrong epsilon or a skipped batch norm shows.
inline void RandomiseForComparison(torch::nn::Module& model) {
  torch::NoGradGuard no_grad;
  for (const auto& item : model.named_modules()) {
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm2dImpl*>(item.value().get())) {
      bn->running_mean.uniform_(-0.5, 0.5);
      bn->running_var.uniform_(0.3, 3.0);
      bn->weight.uniform_(0.5, 1.5);
      bn->bias.uniform_(-0.3, 0.3);
    }
    const std::string& key = item.key();
    if (key.size() >= 8 && key.compare(key.size() - 8, 8, "head.out") == 0)
      dynamic_cast<torch::nn::LinearImpl&>(*item.value()).weight.mul_(40);
  }
}

}  // namespace graspvs::test
