// The grasp CNN's training losses beyond the paper's MSE against one drawn target.
#pragma once

#include <ATen/core/Tensor.h>

namespace graspvs {

// train.target nearest: each instance is trained toward the positive rectangle its prediction
// is nearest to (the MSE of the codec's outputs, min over the image's positives), so the net
// learns one of the grasps instead of the average of all. pred [B, D], all_targets [B, P, D]
// (padded by repeating a real target; a duplicate does not change the min). Returns a scalar.
// weights: undefined (the plain mean over D) or [D], each output's weight in the mean over D,
// used both to pick the nearest positive and in the loss (train.weight_*).
at::Tensor NearestTargetLoss(const at::Tensor& pred, const at::Tensor& all_targets,
                             const at::Tensor& weights = {});

// The weights [D] for the codec's outputs (x, y, w, h, then the angle's one or two outputs), or
// an undefined tensor when all three are 1 (the paper's MSE, unchanged).
at::Tensor GraspOutputWeights(int dims, double position, double size, double angle);

}  // namespace graspvs
