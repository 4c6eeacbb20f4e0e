// The paper's augmentation: a window (320x320) slides over the image (640x480) on a grid of
// offsets, limited so that every labelled rectangle stays inside the window; each crop is
// resized to out_size (224x224) and its labels shifted and scaled with it.
//
// Instances are an index (image, offsets, target), never files: crops are cut on demand.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspvs/data/cornell.h"

namespace cv {
class Mat;
}

namespace graspvs {

struct CropOptions {
  int window = 320;    // side of the square window, source pixels
  int out_size = 224;  // side of the network input
  // Grid step of the window offsets, source pixels; real-valued (offsets are rounded), so the
  // count per image can be matched: 10.2 gives 337.8 per image on the Cornell sample, which
  // extrapolates to 298,963 over the 885 CGD images (paper: 297,338; see docs/data.md).
  double stride = 10.2;
  uint64_t seed = 0;   // draws each instance's training target

  std::string Validate() const;  // empty when valid
  double Scale() const { return static_cast<double>(out_size) / window; }
};

struct CropInstance {
  int image = 0;   // index into CornellDataset::images
  int ox = 0, oy = 0;  // window offset in source pixels
  int target = 0;  // index into that image's positives: the one training target, drawn once
};

// Offsets [x_lo, x_hi] x [y_lo, y_hi] (inclusive) that keep all positives inside the window.
struct OffsetRange {
  int x_lo = 0, x_hi = -1, y_lo = 0, y_hi = -1;
  bool Empty() const { return x_lo > x_hi || y_lo > y_hi; }
};
OffsetRange FeasibleOffsets(const CornellImage& image, const CropOptions& options);

// Offsets x_lo + round(k * stride) (k = 0, 1, ...) up to x_hi, likewise for y. The target of each
// instance is a function of (seed, image id, offsets) only, so it does not change when the
// index is built over another subset of images.
std::vector<CropInstance> BuildCropIndex(const CornellDataset& ds,
                                         const std::vector<int>& image_indices,
                                         const CropOptions& options);
// The positive whose centre is nearest the mean of the image's positives' centres (the first on a
// tie): train.target central trains every crop of the image toward it, so the same physical grasp
// is the target under every crop, turn and mirror. -1 without positives.
int CentralPositive(const CornellImage& image);
// Instances per image for the given images (same order), without building the index.
std::vector<int> CountCrops(const CornellDataset& ds, const std::vector<int>& image_indices,
                            const CropOptions& options);

// The out_size x out_size crop of `image` (the source image, already decoded).
cv::Mat MakeCrop(const cv::Mat& image, const CropInstance& instance, const CropOptions& options);
// All positives of the instance's image in crop pixels (for scoring); the target is [target].
std::vector<Corners> CropLabels(const CornellImage& image, const CropInstance& instance,
                                const CropOptions& options);

}  // namespace graspvs
