#include "graspvs/train/vs_loss.h"

#include <torch/torch.h>

#include "graspvs/common/error.h"

namespace graspvs {

at::Tensor VsLoss(const at::Tensor& pred, const at::Tensor& label, const std::string& loss, double floor) {
  if (loss == "mse") return torch::mse_loss(pred, label);
  if (loss == "relative") {
    const at::Tensor err2 = (pred - label).pow(2).sum(1);
    return (err2 / (label.pow(2).sum(1) + floor * floor)).mean();
  }
  throw OptionError("train.loss must be mse or relative, got '" + loss + "'");
}

}  // namespace graspvs
