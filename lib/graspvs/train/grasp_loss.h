// The grasp CNN's training losses beyond the paper's MSE against one drawn target.
#pragma once

#include <ATen/core/Tensor.h>

namespace graspvs {

// train.target nearest: each instance is trained toward the positive rectangle its prediction
// is nearest to (the MSE of the codec's outputs, min over the image's positives), so the net
// learns one of the grasps instead of the average of all. pred [B, D], all_targets [B, P, D]
// (padded by repeating a real target; a duplicate does not change the min). Returns a scalar.
at::Tensor NearestTargetLoss(const at::Tensor& pred, const at::Tensor& all_targets);

}  // namespace graspvs
