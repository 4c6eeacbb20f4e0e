// Augmentation beyond the paper's sliding crops, for a small dataset: each training instance is
// seen, every epoch, under a fresh random rotation (any angle), scale, mirror and photometric
// change. The image and all its labelled rectangles go through one affine map, and the map is
// shifted (and, if need be, shrunk) so that every positive rectangle stays inside the crop.
// Draws are a function of (seed, epoch, instance), so a resumed run sees the same crops.
// No LibTorch.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "graspvs/data/cornell.h"
#include "graspvs/data/crops.h"
#include "graspvs/geometry/rectangle.h"

namespace cv {
class Mat;
}

namespace graspvs {

class Rng;

struct AugmentOptions {
  double rotation_deg = 0;  // rotation uniform in [-r, r] degrees (180: any angle)
  double scale_min = 1;     // content scale uniform in [scale_min, scale_max]
  double scale_max = 1;
  bool flip = false;        // mirror left-right with probability 1/2
  // The window's centre moved by uniform [-s, s] source pixels on each axis: the crop grid's
  // stride leaves the object at a few places against the network's cells; this fills the rest.
  double shift_px = 0;
  double brightness = 0;    // offset uniform in [-b, b] * 255
  double contrast = 0;      // gain about the crop's mean uniform in [1 - c, 1 + c]
  double saturation = 0;    // colour about the grey uniform in [1 - s, 1 + s]
  bool channel_shuffle = false;  // the colour channels in a random order (1 of 6)
  double invert = 0;        // the negative image with this probability

  bool Geometric() const { return rotation_deg != 0 || scale_min != 1 || scale_max != 1 || flip || shift_px != 0; }
  bool Photometric() const {
    return brightness != 0 || contrast != 0 || saturation != 0 || channel_shuffle || invert != 0;
  }
  bool Enabled() const { return Geometric() || Photometric(); }
  std::string Validate() const;  // empty when valid, else "augment.<key> ..."
};

// The out_size x out_size input of `instance` under this draw, and every positive rectangle of
// its image in input pixels (`labels`, in the image's order: the instance's target is
// labels[instance.target]). With augmentation off it is MakeCrop and CropLabels exactly.
cv::Mat AugmentedCrop(const cv::Mat& image, const CornellImage& im, const CropInstance& instance,
                      const CropOptions& crop, const AugmentOptions& augment, uint64_t draw_seed,
                      std::vector<Corners>* labels);

// One draw of the photometric change, so that it can be applied alike to several images (a VS
// pair's two views). Draws what `a` enables only: a config without channel_shuffle and invert
// sees the same stream as before they existed.
struct PhotometricDraw {
  double offset = 0, gain = 1, colour = 1;
  std::array<int, 3> channels{0, 1, 2};  // output channel c takes input channel channels[c]
  bool invert = false;
};
PhotometricDraw DrawPhotometric(const AugmentOptions& a, Rng& rng);
// Saturation about the grey, contrast about `mean` (grey levels), brightness, then the channel
// order and the negative; 8-bit BGR in place, saturated to [0, 255].
void ApplyPhotometric(const PhotometricDraw& d, double mean, cv::Mat* bgr);
// The grey mean that ApplyPhotometric's contrast turns about when an image stands alone.
double GreyMean(const cv::Mat& bgr);

// Test-time augmentation (predict.*): the network sees its input window under `rotations`
// rotations by k * 360 / rotations degrees about the centre (and each of them mirrored too, with
// mirror); every answer is mapped back to the window, and the prediction is their mean (centre,
// width and height; the angle by its doubled-angle vector, as a grasp is the same turned by 180).
// A model trained under rotation_deg 180 and flip sees nothing new. 1 and false: off.
struct TestTimeAugment {
  int rotations = 1;
  bool mirror = false;
  int Views() const { return rotations * (mirror ? 2 : 1); }
  std::string Validate() const;  // empty when valid, else "predict.<key> ..."
};

// The Views() inputs for `input` (a square 8-bit BGR window), in a fixed order: input (as is)
// first. `maps` receives each view's 2x3 affine map, input pixels -> view pixels.
std::vector<cv::Mat> TestTimeViews(const cv::Mat& input, const TestTimeAugment& t, std::vector<std::array<double, 6>>* maps);
// The mean of the views' predictions (in view pixels), each mapped back to input pixels.
GraspRect MergeTestTimeViews(const std::vector<GraspRect>& predictions, const std::vector<std::array<double, 6>>& maps);

}  // namespace graspvs
