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

TEST(GraspLoss, OutputWeightsScaleEachGroupAndPickTheNearestByTheWeightedDistance) {
  EXPECT_FALSE(GraspOutputWeights(6, 1, 1, 1).defined());  // the paper's MSE, untouched
  const torch::Tensor w6 = GraspOutputWeights(6, 16, 4, 1);
  EXPECT_TRUE(torch::equal(w6, torch::tensor({16.f, 16.f, 4.f, 4.f, 1.f, 1.f})));
  EXPECT_TRUE(torch::equal(GraspOutputWeights(5, 2, 3, 0.5), torch::tensor({2.f, 2.f, 3.f, 3.f, 0.5f})));
  EXPECT_THROW(GraspOutputWeights(4, 1, 1, 2), c10::Error);
  // D = 6, one instance, two positives: A is 0.5 away in x only, B 1 away in the angle's first
  // output only. Unweighted B is farther (1/6 against 0.25/6); with position weight 16, A costs
  // 16 * 0.25 / 6 = 4/6 and B 1/6, so B is the nearest.
  const torch::Tensor pred = torch::zeros({1, 6});
  const torch::Tensor all = torch::tensor({{{0.5f, 0.f, 0.f, 0.f, 0.f, 0.f}, {0.f, 0.f, 0.f, 0.f, 1.f, 0.f}}});
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, all).item<float>(), 0.25f / 6);
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, all, w6).item<float>(), 1.f / 6);
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, all.slice(1, 0, 1), w6).item<float>(), 4.f / 6);
  EXPECT_THROW(NearestTargetLoss(pred, all, torch::ones({5})), c10::Error);
}

}  // namespace
}  // namespace graspvs
