#include "graspvs/train/grasp_loss.h"

#include <torch/torch.h>

namespace graspvs {

at::Tensor NearestTargetLoss(const at::Tensor& pred, const at::Tensor& all_targets,
                             const at::Tensor& weights) {
  TORCH_CHECK(pred.dim() == 2 && all_targets.dim() == 3 && all_targets.size(0) == pred.size(0) &&
                  all_targets.size(2) == pred.size(1),
              "NearestTargetLoss: pred [B, D] and targets [B, P, D], got ", pred.sizes(), " and ",
              all_targets.sizes());
  TORCH_CHECK(!weights.defined() || (weights.dim() == 1 && weights.size(0) == pred.size(1)),
              "NearestTargetLoss: weights [D], got ", weights.sizes());
  // [B, 1, D] - [B, P, D] -> per-positive MSE [B, P] -> min over P -> mean over the batch.
  torch::Tensor sq = (pred.unsqueeze(1) - all_targets).pow(2);
  if (weights.defined()) sq = sq * weights;
  return std::get<0>(sq.mean(-1).min(1)).mean();
}

at::Tensor GraspOutputWeights(int dims, double position, double size, double angle) {
  TORCH_CHECK(dims == 5 || dims == 6, "GraspOutputWeights: 5 or 6 outputs, got ", dims);
  if (position == 1 && size == 1 && angle == 1) return {};
  std::vector<float> w(dims, static_cast<float>(angle));
  w[0] = w[1] = static_cast<float>(position);
  w[2] = w[3] = static_cast<float>(size);
  return torch::tensor(w);
}

}  // namespace graspvs
