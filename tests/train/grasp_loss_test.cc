#include "graspvs/train/grasp_loss.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace graspvs {
namespace {

TEST(GraspLoss, NearestTargetIsTheMinOverPositivesByHand) {
  // Two instances, D = 2, P = 2. Instance 0 sits on its second target; instance 1 is 1 and 3
  // away (per component) from its two: per-positive MSE 1 and 9 -> min 1.
  const torch::Tensor pred = torch::tensor({{0.f, 0.f}, {1.f, 1.f}});
  const torch::Tensor all = torch::tensor({{{5.f, 5.f}, {0.f, 0.f}}, {{2.f, 2.f}, {4.f, 4.f}}});
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, all).item<float>(), (0.f + 1.f) / 2);
  // Padding by repeating a target changes nothing.
  const torch::Tensor padded = torch::cat({all, all.slice(1, 0, 1)}, 1);
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, padded).item<float>(), 0.5f);
  // With one positive it is the MSE.
  const torch::Tensor one = all.slice(1, 0, 1);
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, one).item<float>(), torch::mse_loss(pred, one.squeeze(1)).item<float>());
  // Gradients flow to the prediction, toward the nearest target only.
  const torch::Tensor p = pred.clone().requires_grad_(true);
  NearestTargetLoss(p, all).backward();
  EXPECT_FLOAT_EQ(p.grad()[1][0].item<float>(), 2 * (1.f - 2.f) / 2 / 2);  // d/dp of mean over D and B
  EXPECT_FLOAT_EQ(p.grad()[0][0].item<float>(), 0.f);
  EXPECT_THROW(NearestTargetLoss(pred, pred), c10::Error);
}

}  // namespace
}  // namespace graspvs
