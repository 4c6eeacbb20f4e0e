// The grasp CNN's training losses beyond the paper's MSE against one drawn target.
#pragma once

#include <ATen/core/Tensor.h>

namespace graspvs {

// How a rectangle's error to a positive is measured, per codec output before the (weighted) mean
// over outputs: squared (train.loss mse, the paper's) or absolute (train.loss l1, whose pull does
// not fade as the error shrinks, so the last pixels of a centre still train).
enum class RectLoss { kSquared, kAbsolute };

// train.target nearest: each instance is trained toward the positive rectangle its prediction
// is nearest to (the MSE of the codec's outputs, min over the image's positives), so the net
// learns one of the grasps instead of the average of all. pred [B, D], all_targets [B, P, D]
// (padded by repeating a real target; a duplicate does not change the min). Returns a scalar.
// weights: undefined (the plain mean over D) or [D], each output's weight in the mean over D,
// used both to pick the nearest positive and in the loss (train.weight_*).
at::Tensor NearestTargetLoss(const at::Tensor& pred, const at::Tensor& all_targets,
                             const at::Tensor& weights = {}, RectLoss rect_loss = RectLoss::kSquared);

// model.hypotheses K > 1: pred [B, K * (D + 1)] (GraspTargetCodec's layout: K rectangles, then K
// scores), all_targets [B, P, D]. Each rectangle's cost is NearestTargetLoss's per instance (min
// over the positives); the cheapest rectangle is the winner. Loss: the winner's cost + relax *
// the mean cost of all K (so no rectangle is left untrained) + score_weight * the cross-entropy
// of the scores toward the winner (so the top score picks it at test time). Means over the batch.
at::Tensor HypothesesLoss(const at::Tensor& pred, const at::Tensor& all_targets, int hypotheses,
                          double relax, double score_weight, const at::Tensor& weights = {},
                          RectLoss rect_loss = RectLoss::kSquared);

// train.hypothesis_assign cell: the K = G x G rectangles are the cells of a grid over the input
// (row-major), as in Redmon and Angelova's MultiGrasp: rectangle k trains toward the nearest
// positive whose centre lies in cell k (no pull when the cell has none), and score k is the
// logit that cell k holds a positive's centre (binary cross-entropy). Loss: the mean cost over
// the cells that hold a positive + score_weight * the mean cross-entropy over all B K cells.
// quality > 0 (train.hypothesis_score_quality): a held cell's score target is its rectangle's
// fit instead of 1, exp(-cost / quality) with the cost not differentiated, so that of two cells
// that hold grasps the top score goes to the one whose rectangle is nearer one (IoU-aware scores).
// anchors A > 1 (model.angle_anchors): pred holds K A rectangles, k = cell * A + a, and anchor a
// of a cell trains toward the cell's positives whose angle is nearest a * 180 / A degrees
// (AngleAnchor); hypotheses is still the cells' count K.
// cover f > 0 (train.hypothesis_cover): a cell also holds every positive whose rectangle, shrunk
// by f about its centre, covers the cell's middle (CoversCellMiddles), so a cell between two
// grasps or in a ring of them holds none and learns a low score, and a grasp spreads over the
// cells it lies on (as a grasp-quality map does) instead of living in the one cell of its centre.
at::Tensor HypothesesCellLoss(const at::Tensor& pred, const at::Tensor& all_targets, int hypotheses,
                              double score_weight, const at::Tensor& weights = {}, double quality = 0,
                              int anchors = 1, double cover = 0, RectLoss rect_loss = RectLoss::kSquared);

// [B, G G, P] bool: whether the middle of cell k of the G x G grid (row-major, codec units) lies
// inside positive p's rectangle shrunk by `fraction` about its centre (|along w| <= f w / 2,
// |along h| <= f h / 2). targets [B, P, D], D = 5 or 6 (GraspTargetCodec).
at::Tensor CoversCellMiddles(const at::Tensor& targets, int grid, double fraction);

// Each target's angle anchor [..] (long): the a in [0, A) whose a * 180 / A degrees is nearest its
// angle on the half-turn. targets [.., D], D = 5 (theta' = theta / 90 deg) or 6 (cos 2t, sin 2t).
at::Tensor AngleAnchor(const at::Tensor& targets, int anchors);

// The weights [D] for the codec's outputs (x, y, w, h, then the angle's one or two outputs), or
// an undefined tensor when all three are 1 (the paper's MSE, unchanged).
at::Tensor GraspOutputWeights(int dims, double position, double size, double angle);

}  // namespace graspvs
