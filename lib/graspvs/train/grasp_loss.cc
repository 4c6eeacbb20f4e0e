#include "graspvs/train/grasp_loss.h"

#include <cmath>

#include <torch/torch.h>

#include "graspvs/data/grasp_codec.h"
#include "graspvs/models/cells.h"

namespace graspvs {

namespace {

// Each of K rectangles' (weighted) mean squared or absolute error to each positive:
// rects [B, K, D], positives [B, P, D] -> [B, K, 1, D] - [B, 1, P, D] -> [B, K, P].
torch::Tensor ErrorToPositives(const torch::Tensor& rects, const at::Tensor& positives, const at::Tensor& weights,
                               RectLoss rect_loss) {
  const torch::Tensor d = rects.unsqueeze(2) - positives.unsqueeze(1);
  torch::Tensor e = rect_loss == RectLoss::kAbsolute ? d.abs() : d.pow(2);
  if (weights.defined()) e = e * weights;
  return e.mean(-1);
}

// K hypotheses' outputs (GraspTargetCodec's layout) taken apart for a loss: the rectangles
// [B, K, D], the scores [B, K], and each rectangle's cost to each positive [B, K, P].
struct HypothesesCost {
  torch::Tensor rects, scores, cost;
};

HypothesesCost CostOfHypotheses(const char* who, const at::Tensor& pred, const at::Tensor& all_targets,
                                int64_t K, const at::Tensor& weights, RectLoss rect_loss) {
  TORCH_CHECK(pred.dim() == 2 && all_targets.dim() == 3 && all_targets.size(0) == pred.size(0), who,
              ": pred [B, K (D + 1)] and targets [B, P, D], got ", pred.sizes(), " and ", all_targets.sizes());
  const int64_t B = pred.size(0), D = all_targets.size(2);
  TORCH_CHECK(pred.size(1) == K * (D + 1), who, ": ", pred.size(1), " outputs for K = ", K, ", D = ", D);
  TORCH_CHECK(!weights.defined() || (weights.dim() == 1 && weights.size(0) == D), who, ": weights [D], got ",
              weights.sizes());
  HypothesesCost h;
  h.rects = pred.slice(1, 0, K * D).reshape({B, K, D});
  h.scores = pred.slice(1, K * D);
  h.cost = ErrorToPositives(h.rects, all_targets, weights, rect_loss);
  return h;
}

}  // namespace

at::Tensor NearestTargetLoss(const at::Tensor& pred, const at::Tensor& all_targets,
                             const at::Tensor& weights, RectLoss rect_loss) {
  TORCH_CHECK(pred.dim() == 2 && all_targets.dim() == 3 && all_targets.size(0) == pred.size(0) &&
                  all_targets.size(2) == pred.size(1),
              "NearestTargetLoss: pred [B, D] and targets [B, P, D], got ", pred.sizes(), " and ",
              all_targets.sizes());
  TORCH_CHECK(!weights.defined() || (weights.dim() == 1 && weights.size(0) == pred.size(1)),
              "NearestTargetLoss: weights [D], got ", weights.sizes());
  // Per-positive error [B, P] -> min over P -> mean over the batch.
  return std::get<0>(ErrorToPositives(pred.unsqueeze(1), all_targets, weights, rect_loss).select(1, 0).min(1)).mean();
}

at::Tensor HypothesesLoss(const at::Tensor& pred, const at::Tensor& all_targets, int hypotheses,
                          double relax, double score_weight, const at::Tensor& weights, RectLoss rect_loss) {
  TORCH_CHECK(hypotheses >= 2, "HypothesesLoss: K >= 2 hypotheses, got ", hypotheses);
  const HypothesesCost h = CostOfHypotheses("HypothesesLoss", pred, all_targets, hypotheses, weights, rect_loss);
  const torch::Tensor cost = std::get<0>(h.cost.min(2));  // each rectangle's nearest positive: [B, K]
  const torch::Tensor winner = cost.detach().argmin(1);   // [B]
  const torch::Tensor won = cost.gather(1, winner.unsqueeze(1)).squeeze(1);
  return won.mean() + relax * cost.mean() + score_weight * torch::nn::functional::cross_entropy(h.scores, winner);
}

at::Tensor AngleAnchor(const at::Tensor& targets, int anchors) {
  TORCH_CHECK(anchors >= 1, "AngleAnchor: anchors >= 1, got ", anchors);
  const int64_t D = targets.size(-1);
  TORCH_CHECK(D == 5 || D == 6, "AngleAnchor: targets [.., 5 or 6], got ", targets.sizes());
  // 2 theta in (-pi, pi], the anchors at 2 pi a / A; the nearest by rounding, A wraps to 0.
  const torch::Tensor two_theta = D == 5 ? targets.select(-1, 4) * M_PI : torch::atan2(targets.select(-1, 5), targets.select(-1, 4));
  return torch::remainder(torch::round(two_theta * (anchors / (2 * M_PI))), anchors).to(torch::kLong);
}

at::Tensor CoversCellMiddles(const at::Tensor& targets, int grid, double fraction) {
  TORCH_CHECK(grid >= 2, "CoversCellMiddles: grid >= 2, got ", grid);
  TORCH_CHECK(fraction > 0, "CoversCellMiddles: fraction > 0, got ", fraction);
  const int64_t D = targets.size(-1), G = grid;
  TORCH_CHECK(targets.dim() == 3 && (D == 5 || D == 6), "CoversCellMiddles: targets [B, P, 5 or 6], got ", targets.sizes());
  const torch::Tensor mid = CellMiddles(G, targets);
  const torch::Tensor mx = mid.repeat({G}).view({1, G * G, 1}), my = mid.repeat_interleave(G).view({1, G * G, 1});
  const auto at = [&](int i) { return targets.select(2, i).unsqueeze(1); };  // [B, 1, P]
  const torch::Tensor theta = D == 5 ? at(4) * (M_PI / 2) : torch::atan2(at(5), at(4)) / 2;
  const torch::Tensor c = torch::cos(theta), s = torch::sin(theta), dx = mx - at(0), dy = my - at(1);
  // The middle in the rectangle's frame: along the opening (w) and along the plates (h).
  const torch::Tensor u = dx * c + dy * s, v = dy * c - dx * s;
  return (u.abs() <= at(2) * (fraction / 2)) & (v.abs() <= at(3) * (fraction / 2));
}

at::Tensor HypothesesCellLoss(const at::Tensor& pred, const at::Tensor& all_targets, int hypotheses,
                              double score_weight, const at::Tensor& weights, double quality, int anchors,
                              double cover, RectLoss rect_loss) {
  const int64_t G = HypothesesGrid(hypotheses), A = anchors, K = hypotheses * A;
  TORCH_CHECK(quality >= 0, "HypothesesCellLoss: quality >= 0, got ", quality);
  TORCH_CHECK(G > 1, "HypothesesCellLoss: K must be a square > 1, got ", hypotheses);
  TORCH_CHECK(A >= 1, "HypothesesCellLoss: anchors >= 1, got ", anchors);
  TORCH_CHECK(all_targets.dim() == 3 && all_targets.size(2) >= 2, "HypothesesCellLoss: targets [B, P, D >= 2], got ",
              all_targets.sizes());
  const HypothesesCost h = CostOfHypotheses("HypothesesCellLoss", pred, all_targets, K, weights, rect_loss);
  // Each positive's cell: its centre (codec units, [-1, 1] across the input) on the G x G grid;
  // then its rectangle, cell * A + its angle's anchor.
  const torch::Tensor ij = ((all_targets.slice(2, 0, 2) + 1) * (G / 2.0)).floor().clamp(0, G - 1).to(torch::kLong);
  torch::Tensor slot = ij.select(2, 1) * G + ij.select(2, 0);  // [B, P]
  const torch::Tensor anchor = A > 1 ? AngleAnchor(all_targets, anchors) : torch::Tensor();  // [B, P]
  if (A > 1) slot = slot * A + anchor;
  const int64_t B = all_targets.size(0), P = all_targets.size(1);
  torch::Tensor mine = slot.unsqueeze(1) == torch::arange(K, slot.options()).view({1, K, 1});  // [B, K, P]
  if (cover > 0) {  // also every positive whose (shrunk) rectangle covers the cell's middle, at its anchor
    torch::Tensor covers = CoversCellMiddles(all_targets, static_cast<int>(G), cover).unsqueeze(2);  // [B, G G, 1, P]
    if (A > 1)
      covers = covers & (anchor.view({B, 1, 1, P}) == torch::arange(A, slot.options()).view({1, 1, A, 1}));
    mine = mine | covers.reshape({B, K, P});
  }
  // Each rectangle toward the nearest positive of its own slot; slots without one: no pull.
  const torch::Tensor cost = std::get<0>(torch::where(mine, h.cost, torch::full({}, 1e9, h.cost.options())).min(2));
  const torch::Tensor has = mine.any(2).to(pred.scalar_type());  // [B, K]
  const torch::Tensor rect = (cost * has).sum() / has.sum().clamp_min(1);
  const torch::Tensor target = quality > 0 ? has * torch::exp(-cost.detach() / quality) : has;
  return rect + score_weight * torch::nn::functional::binary_cross_entropy_with_logits(h.scores, target);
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
