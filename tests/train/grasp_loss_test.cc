#include "graspvs/train/grasp_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <torch/torch.h>

#include "graspvs/data/grasp_codec.h"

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

TEST(GraspLoss, HypothesesLossIsTheWinnersCostPlusTheRelaxedMeanPlusTheScoresCrossEntropy) {
  // B = 1, K = 2, D = 2, P = 2. Rectangle 0 = (0, 0), rectangle 1 = (3, 3); positives (1, 1) and
  // (3, 4). Costs: rect 0: min(1, (9 + 16) / 2) = 1; rect 1: min((4 + 4) / 2, (0 + 1) / 2) = 0.5.
  // Winner: 1. Scores (0, 0): cross-entropy ln 2.
  const torch::Tensor pred = torch::tensor({{0.f, 0.f, 3.f, 3.f, 0.f, 0.f}});
  const torch::Tensor all = torch::tensor({{{1.f, 1.f}, {3.f, 4.f}}});
  const double relax = 0.1, score_weight = 0.5;
  EXPECT_NEAR(HypothesesLoss(pred, all, 2, relax, score_weight).item<float>(),
              0.5 + relax * (1 + 0.5) / 2 + score_weight * std::log(2.0), 1e-6);
  // Scores that already pick the winner cost (almost) nothing.
  const torch::Tensor sure = torch::tensor({{0.f, 0.f, 3.f, 3.f, -20.f, 20.f}});
  EXPECT_NEAR(HypothesesLoss(sure, all, 2, 0, 1).item<float>(), 0.5, 1e-6);
  // Gradients: the winner is pulled toward its nearest positive, the loser only by relax.
  const torch::Tensor p = pred.clone().requires_grad_(true);
  HypothesesLoss(p, all, 2, relax, score_weight).backward();
  EXPECT_NEAR(p.grad()[0][2].item<float>(), (1 + relax / 2) * 2 * (3 - 3) / 2, 1e-6);
  EXPECT_NEAR(p.grad()[0][3].item<float>(), (1 + relax / 2) * 2 * (3 - 4) / 2, 1e-6);
  EXPECT_NEAR(p.grad()[0][0].item<float>(), relax / 2 * 2 * (0 - 1) / 2, 1e-6);
  EXPECT_NEAR(p.grad()[0][5].item<float>(), score_weight * (0.5 - 1), 1e-6);  // softmax - one-hot
  EXPECT_THROW(HypothesesLoss(pred, all, 3, relax, score_weight), c10::Error);
  EXPECT_THROW(HypothesesLoss(pred, all, 1, relax, score_weight), c10::Error);
}

TEST(GraspLoss, HypothesesCellLossTrainsEachCellTowardItsOwnPositivesByHand) {
  // B = 1, K = 4 (a 2 x 2 grid, row-major), D = 2. Positives (-0.5, -0.5) in cell 0, (0.5, 0.6)
  // and (0.6, 0.4) in cell 3. Rectangle 0 = (-0.5, -0.3): cost (0 + 0.04) / 2 = 0.02; rectangle
  // 3 = (0.5, 0.5): min((0 + 0.01) / 2, (0.01 + 0.01) / 2) = 0.005; cells 1 and 2 hold none.
  // Scores 0: each cell's cross-entropy ln 2.
  const torch::Tensor all = torch::tensor({{{-0.5f, -0.5f}, {0.5f, 0.6f}, {0.6f, 0.4f}}});
  const torch::Tensor pred =
      torch::tensor({{-0.5f, -0.3f, 9.f, -9.f, -9.f, 9.f, 0.5f, 0.5f, 0.f, 0.f, 0.f, 0.f}});
  const double score_weight = 0.5;
  EXPECT_NEAR(HypothesesCellLoss(pred, all, 4, score_weight).item<float>(),
              (0.02 + 0.005) / 2 + score_weight * std::log(2.0), 1e-6);
  // Scores that say "cells 0 and 3" cost (almost) nothing beyond the rectangles.
  const torch::Tensor sure =
      torch::tensor({{-0.5f, -0.3f, 9.f, -9.f, -9.f, 9.f, 0.5f, 0.5f, 30.f, -30.f, -30.f, 30.f}});
  EXPECT_NEAR(HypothesesCellLoss(sure, all, 4, 1).item<float>(), 0.0125, 1e-6);
  // Gradients: a cell's rectangle moves toward its own nearest positive; empty cells not at all.
  const torch::Tensor p = pred.clone().requires_grad_(true);
  HypothesesCellLoss(p, all, 4, score_weight).backward();
  EXPECT_NEAR(p.grad()[0][1].item<float>(), 0.5 * 2 * (-0.3 + 0.5) / 2, 1e-6);  // rect 0, y
  EXPECT_NEAR(p.grad()[0][7].item<float>(), 0.5 * 2 * (0.5 - 0.6) / 2, 1e-6);   // rect 3, y
  for (int j = 2; j < 6; ++j) EXPECT_EQ(p.grad()[0][j].item<float>(), 0.f) << j;
  // A positive on the border (x = 1) belongs to the last column, not outside the grid.
  const torch::Tensor edge = torch::tensor({{{1.f, -1.f}}});
  const torch::Tensor q = torch::zeros({1, 12}).requires_grad_(true);
  HypothesesCellLoss(q, edge, 4, 1).backward();
  EXPECT_NE(q.grad()[0][2].item<float>(), 0.f);  // cell 1 = (column 1, row 0)
  // quality 0.01: the held cells' score targets are their fits, e^(-0.02 / 0.01) for cell 0 and
  // e^(-0.005 / 0.01) for cell 3 (empty cells still 0); the score's gradient at logit 0 is
  // score_weight (1/2 - target) / (B K); the rectangles' gradients are as before.
  const torch::Tensor r = pred.clone().requires_grad_(true);
  HypothesesCellLoss(r, all, 4, score_weight, {}, 0.01).backward();
  EXPECT_NEAR(r.grad()[0][8].item<float>(), score_weight * (0.5 - std::exp(-2.0)) / 4, 1e-6);
  EXPECT_NEAR(r.grad()[0][9].item<float>(), score_weight * 0.5 / 4, 1e-6);
  EXPECT_NEAR(r.grad()[0][11].item<float>(), score_weight * (0.5 - std::exp(-0.5)) / 4, 1e-6);
  EXPECT_NEAR(r.grad()[0][1].item<float>(), p.grad()[0][1].item<float>(), 1e-7);
  EXPECT_THROW(HypothesesCellLoss(pred, all, 4, 1, {}, -1), c10::Error);
  EXPECT_THROW(HypothesesCellLoss(pred, all, 3, 1), c10::Error);  // not a square
  EXPECT_EQ(HypothesesGrid(16), 4);
  EXPECT_EQ(HypothesesGrid(8), 0);
  EXPECT_EQ(HypothesesGrid(1), 0);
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
