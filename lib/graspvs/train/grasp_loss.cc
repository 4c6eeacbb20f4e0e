#include "graspvs/train/grasp_loss.h"

#include <torch/torch.h>

namespace graspvs {

at::Tensor NearestTargetLoss(const at::Tensor& pred, const at::Tensor& all_targets) {
  TORCH_CHECK(pred.dim() == 2 && all_targets.dim() == 3 && all_targets.size(0) == pred.size(0) &&
                  all_targets.size(2) == pred.size(1),
              "NearestTargetLoss: pred [B, D] and targets [B, P, D], got ", pred.sizes(), " and ",
              all_targets.sizes());
  // [B, 1, D] - [B, P, D] -> per-positive MSE [B, P] -> min over P -> mean over the batch.
  const torch::Tensor per = (pred.unsqueeze(1) - all_targets).pow(2).mean(-1);
  return std::get<0>(per.min(1)).mean();
}

}  // namespace graspvs
