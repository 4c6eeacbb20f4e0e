#include "graspvs/train/grasp_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>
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

TEST(GraspLoss, AbsoluteRectLossIsTheMeanAbsoluteErrorToTheNearestPositiveByHand) {
  // The instances of the test above: instance 1 is 1 and 3 away per component (mean |e| 1 and 3 ->
  // min 1); instance 0 sits on a target. With outputs 0.1 off, the absolute loss is 0.1 where the
  // squared one is 0.01: its pull does not fade with the error.
  const torch::Tensor pred = torch::tensor({{0.f, 0.f}, {1.f, 1.f}});
  const torch::Tensor all = torch::tensor({{{5.f, 5.f}, {0.f, 0.f}}, {{2.f, 2.f}, {4.f, 4.f}}});
  EXPECT_FLOAT_EQ(NearestTargetLoss(pred, all, {}, RectLoss::kAbsolute).item<float>(), (0.f + 1.f) / 2);
  const torch::Tensor near = torch::tensor({{0.1f, -0.1f}});
  const torch::Tensor origin = torch::zeros({1, 1, 2});
  EXPECT_NEAR(NearestTargetLoss(near, origin, {}, RectLoss::kAbsolute).item<float>(), 0.1, 1e-7);
  EXPECT_NEAR(NearestTargetLoss(near, origin).item<float>(), 0.01, 1e-7);
  // Weighted: (2 |0.1| + 1 |-0.1|) / 2.
  EXPECT_NEAR(NearestTargetLoss(near, origin, torch::tensor({2.f, 1.f}), RectLoss::kAbsolute).item<float>(), 0.15, 1e-7);
  // The gradient is the error's sign over D and B, whatever its size.
  const torch::Tensor p = near.clone().requires_grad_(true);
  NearestTargetLoss(p, origin, {}, RectLoss::kAbsolute).backward();
  EXPECT_FLOAT_EQ(p.grad()[0][0].item<float>(), 0.5f);
  EXPECT_FLOAT_EQ(p.grad()[0][1].item<float>(), -0.5f);
  // The cells' loss measures each cell's rectangle the same way: one cell of 4 holds the positive
  // (0.5, 0.5) (codec units: cell 3 of the 2 x 2 grid); its rectangle is 0.1 off per output, the
  // other cells hold none; scores sure: the rectangle part alone, mean |e| 0.1 (squared: 0.01).
  const torch::Tensor positive = torch::tensor({0.5f, 0.5f, 0.2f, 0.1f, 0.3f}).view({1, 1, 5});
  torch::Tensor cells = torch::zeros({1, 4 * 6});
  cells.slice(1, 15, 20) = positive.view({5}) + 0.1f;
  cells.slice(1, 20, 24) = torch::tensor({-40.f, -40.f, -40.f, 40.f});
  EXPECT_NEAR(HypothesesCellLoss(cells, positive, 4, 1, {}, 0, 1, 0, RectLoss::kAbsolute).item<float>(), 0.1, 1e-5);
  EXPECT_NEAR(HypothesesCellLoss(cells, positive, 4, 1).item<float>(), 0.01, 1e-5);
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

TEST(GraspLoss, AngleAnchorIsTheNearestOfAEvenlySpacedAnglesOnTheHalfTurn) {
  // A = 3: anchors at 0, 60 and 120 (= -60) degrees. Both encodings give the same anchors.
  const std::vector<double> deg = {0, 25, 35, 60, 85, -60, -89, 89, -25};
  const std::vector<int64_t> want = {0, 0, 1, 1, 1, 2, 2, 1, 0};
  std::vector<float> theta, sincos;
  for (double d : deg) {
    const double t = d * M_PI / 180;
    theta.insert(theta.end(), {0, 0, 0, 0, static_cast<float>(t / (M_PI / 2))});
    sincos.insert(sincos.end(), {0, 0, 0, 0, static_cast<float>(std::cos(2 * t)), static_cast<float>(std::sin(2 * t))});
  }
  const int64_t n = static_cast<int64_t>(deg.size());
  const torch::Tensor a5 = AngleAnchor(torch::tensor(theta).view({n, 5}), 3);
  const torch::Tensor a6 = AngleAnchor(torch::tensor(sincos).view({n, 6}), 3);
  for (int64_t i = 0; i < n; ++i) {
    EXPECT_EQ(a5[i].item<int64_t>(), want[i]) << deg[i];
    EXPECT_EQ(a6[i].item<int64_t>(), want[i]) << deg[i];
  }
  // A = 2: 0 and 90 degrees; a vertical grasp labelled +89 or -89 is the same anchor.
  const torch::Tensor two = AngleAnchor(torch::tensor(sincos).view({n, 6}), 2);
  EXPECT_EQ(two[6].item<int64_t>(), 1);
  EXPECT_EQ(two[7].item<int64_t>(), 1);
  EXPECT_EQ(two[1].item<int64_t>(), 0);
  EXPECT_EQ(AngleAnchor(torch::tensor(sincos).view({n, 6}), 1).sum().item<int64_t>(), 0);
  EXPECT_THROW(AngleAnchor(torch::zeros({2, 4}), 2), c10::Error);
}

TEST(GraspLoss, AngleAnchorsTrainACellsCrossingGraspsOnTwoRectanglesByHand) {
  // B = 1, 4 cells (2 x 2), A = 2 anchors (0 and 90 degrees), D = 6 (x, y, w, h, cos 2t, sin 2t).
  // Cell 0 holds two grasps across each other: g0 at 0 degrees, g1 at 90.
  const torch::Tensor g0 = torch::tensor({-0.5f, -0.5f, 0.2f, 0.1f, 1.f, 0.f});
  const torch::Tensor g1 = torch::tensor({-0.5f, -0.5f, 0.2f, 0.1f, -1.f, 0.f});
  const torch::Tensor all = torch::stack({g0, g1}).unsqueeze(0);  // [1, 2, 6]
  // Rectangle k = cell * 2 + anchor; 8 rectangles, then 8 scores: sure of slots 0 and 1 only.
  const auto pred_with = [&](const torch::Tensor& r0, const torch::Tensor& r1) {
    std::vector<torch::Tensor> parts = {r0, r1};
    for (int k = 2; k < 8; ++k) parts.push_back(torch::zeros({6}));
    parts.push_back(torch::tensor({30.f, 30.f, -30.f, -30.f, -30.f, -30.f, -30.f, -30.f}));
    return torch::cat(parts).unsqueeze(0);
  };
  // Each anchor on its own grasp: nothing to pay.
  EXPECT_NEAR(HypothesesCellLoss(pred_with(g0, g1), all, 4, 1, {}, 0, 2).item<float>(), 0, 1e-6);
  // Swapped: anchor 0 answers the 90-degree grasp, which is anchor 1's; each pays its own
  // grasp's distance, (2^2) / 6 on the cos output, where one rectangle per cell pays nothing.
  EXPECT_NEAR(HypothesesCellLoss(pred_with(g1, g0), all, 4, 1, {}, 0, 2).item<float>(), 4.0 / 6, 1e-6);
  // The score of an anchor whose cell holds no grasp of its angle is trained toward 0: only g0
  // (anchor 0), so slot 1's sure score of 30 costs its cross-entropy, 30 / 8.
  EXPECT_NEAR(HypothesesCellLoss(pred_with(g0, g1), g0.view({1, 1, 6}), 4, 1, {}, 0, 2).item<float>(), 30.0 / 8,
              1e-4);
  EXPECT_THROW(HypothesesCellLoss(pred_with(g0, g1), all, 4, 1, {}, 0, 3), c10::Error);  // 8 = 4 cells x 2
}

// The cells whose middle a rectangle covers, on a 4 x 4 grid (middles at -0.75, -0.25, 0.25 and
// 0.75 on each axis; cell k = row * 4 + column, rows along y).
TEST(GraspLoss, CoversCellMiddlesByHand) {
  const auto covered = [](const std::vector<float>& rect, double fraction) {
    const int64_t D = static_cast<int64_t>(rect.size());
    const torch::Tensor c = CoversCellMiddles(torch::tensor(rect).view({1, 1, D}), 4, fraction);
    EXPECT_EQ(c.sizes(), (std::vector<int64_t>{1, 16, 1}));
    std::vector<int> cells;
    for (int k = 0; k < 16; ++k)
      if (c[0][k][0].item<bool>()) cells.push_back(k);
    return cells;
  };
  // Centre (0.25, 0.25), w 1.2 along x, h 0.2: x within 0.6 of 0.25, y within 0.1: row 2, columns 1-3.
  EXPECT_EQ(covered({0.25f, 0.25f, 1.2f, 0.2f, 0.f}, 1), (std::vector<int>{9, 10, 11}));
  // Shrunk by half: x within 0.3 of 0.25, the middle column only.
  EXPECT_EQ(covered({0.25f, 0.25f, 1.2f, 0.2f, 0.f}, 0.5), (std::vector<int>{10}));
  // Turned to vertical (theta' = -1, or cos 2t = -1 in the other encoding): column 2, rows 1-3.
  EXPECT_EQ(covered({0.25f, 0.25f, 1.2f, 0.2f, -1.f}, 1), (std::vector<int>{6, 10, 14}));
  EXPECT_EQ(covered({0.25f, 0.25f, 1.2f, 0.2f, -1.f, 0.f}, 1), (std::vector<int>{6, 10, 14}));
  // 45 degrees (y down: the opening runs down-right) about the origin, w 1.5, h 0.2: the middles
  // (-0.25, -0.25) and (0.25, 0.25) lie on its axis 0.35 from the centre; (0.75, 0.75) is 1.06
  // away, beyond w / 2; (0.25, -0.25) is 0.35 off the axis, beyond h / 2.
  EXPECT_EQ(covered({0.f, 0.f, 1.5f, 0.2f, 0.5f}, 1), (std::vector<int>{5, 10}));
  EXPECT_EQ(covered({0.f, 0.f, 1.5f, 0.2f, 0.f, 1.f}, 1), (std::vector<int>{5, 10}));
  EXPECT_THROW(CoversCellMiddles(torch::zeros({1, 1, 5}), 4, 0), c10::Error);
  EXPECT_THROW(CoversCellMiddles(torch::zeros({1, 1, 4}), 4, 1), c10::Error);
}

// cover in the cell loss: a grasp centred in cell 0 of a 2 x 2 grid (middles at +-0.5) whose
// opening reaches cell 1's middle trains cell 1 too (its rectangle toward the grasp, its score
// toward 1); a cell it does not cover is trained toward 0 as before.
TEST(GraspLoss, CoverTrainsTheCellsAGraspLiesOnByHand) {
  const torch::Tensor g = torch::tensor({-0.5f, -0.5f, 2.4f, 0.2f, 0.f});  // x within 1.2 of -0.5: cells 0 and 1
  const torch::Tensor all = g.view({1, 1, 5});
  // Every rectangle on the grasp; only cell 0 sure (score 30), the others -30.
  const auto pred_with = [&](const torch::Tensor& cell1) {
    return torch::cat({g, cell1, g, g, torch::tensor({30.f, -30.f, -30.f, -30.f})}).unsqueeze(0);
  };
  const double w = 2;  // score_weight
  // Without cover, only cell 0 holds the grasp: nothing to pay.
  EXPECT_NEAR(HypothesesCellLoss(pred_with(g), all, 4, w).item<float>(), 0, 1e-6);
  // With cover 1, cell 1 holds it too: its sure -30 costs its cross-entropy, 30 / 4 cells.
  EXPECT_NEAR(HypothesesCellLoss(pred_with(g), all, 4, w, {}, 0, 1, 1).item<float>(), w * 30 / 4, 1e-4);
  // And its rectangle pays its distance: cell 1 at the origin is (0.5^2 + 0.5^2 + 2.4^2 + 0.2^2) / 5
  // from the grasp, over the 2 held cells.
  const double far = (0.25 + 0.25 + 2.4 * 2.4 + 0.04) / 5;
  EXPECT_NEAR(HypothesesCellLoss(pred_with(torch::zeros({5})), all, 4, w, {}, 0, 1, 1).item<float>(),
              far / 2 + w * 30 / 4, 1e-4);
  // Shrunk to half (x within 0.6 of -0.5), cell 1 is not covered: as without cover.
  EXPECT_NEAR(HypothesesCellLoss(pred_with(torch::zeros({5})), all, 4, w, {}, 0, 1, 0.5).item<float>(), 0, 1e-6);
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
