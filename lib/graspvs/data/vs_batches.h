// VS training and evaluation batches: every view decoded once at the model's input size, pairs
// gathered into plain NHWC float buffers (the torch side wraps them without a copy), labels
// computed from the two poses. No LibTorch.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "graspvs/data/augment.h"
#include "graspvs/data/vs_dataset.h"

namespace graspvs {

// Each view of the dataset, resized to width x height (INTER_AREA), 8-bit BGR: 0.17 MB per view
// at 320x180, 0.69 MB at 640x360. Decoded on `threads` threads.
class VsViewCache {
 public:
  VsViewCache(const VsDataset& ds, int width, int height, int threads = 2);
  const cv::Mat& Get(int scene, int view) const { return views_.at(scene).at(view); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  std::vector<std::vector<cv::Mat>> views_;
};

// The pair's label, DESIGN.md's v for (desired, current) with lambda = 1, in SI units.
std::array<double, 6> PairLabel(const VsDataset& ds, const VsPair& p);

// The label of a pair whose two views are both mirrored left-right (lr) and/or up-down (ud).
// Mirrored views are the views of the mirrored table from the mirrored poses, so the label is
// the mirrored one, exactly: left-right S = diag(-1, 1, 1) takes v to S v and the pseudovector
// omega to -S omega: (-vx, vy, vz, wx, -wy, -wz); up-down (vx, -vy, vz, -wx, wy, -wz). (Up to the
// principal point's half pixel: cx = width / 2 mirrors to width / 2 - 1 in pixel indices.)
std::array<double, 6> MirrorLabel(std::array<double, 6> v, bool lr, bool ud);

// Training-time augmentation of the pairs (augment.*: flip and the photometric keys): pair p of
// `pairs` is drawn from Rng::Derive(seed, p), so an epoch's seed gives the same inputs on resume
// and on any rank. Both views get the same mirror and the same photometric draw (its contrast
// about the desired view's mean), and the label the same mirror.
struct VsPairAugment {
  AugmentOptions options;
  uint64_t seed = 0;
};

struct VsBatch {
  int size = 0, width = 0, height = 0;
  std::vector<float> desired, current;  // size * height * width * 3, NHWC, ImageToInput's scale
  std::vector<float> targets;           // size * 6: the label times `scale` (linear, angular)
};

// Pairs [begin, end) of `order` (indices into `pairs`) into `out`, augmented when `augment` is
// given and enables anything.
void FillVsBatch(const VsDataset& ds, const VsViewCache& cache, const std::vector<VsPair>& pairs,
                 const std::vector<int64_t>& order, int64_t begin, int64_t end,
                 const std::array<double, 2>& scale, VsBatch* out, const VsPairAugment* augment = nullptr);

}  // namespace graspvs
