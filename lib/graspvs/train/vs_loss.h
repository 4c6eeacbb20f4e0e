// The VS training loss on a batch of network outputs and labels (both in output units: cm/s,
// deg/s by default). Kept apart from the trainer so that tests can check it on known tensors.
#pragma once

#include <ATen/core/Tensor.h>

#include <string>

namespace graspvs {

// loss "mse": the mean of (pred - label)^2 over the batch and the 6 outputs (the paper's).
// loss "relative": the mean over pairs of sum_i (pred_i - label_i)^2 / (|label|^2 + floor^2):
// each pair's error weighs against its own displacement, so a 3 mm pair counts as much as an
// 80 mm one (the closed loop needs the direction right at every distance); `floor` keeps pairs
// at zero displacement from dominating.
at::Tensor VsLoss(const at::Tensor& pred, const at::Tensor& label, const std::string& loss, double floor);

}  // namespace graspvs
