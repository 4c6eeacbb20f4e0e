// Runs a grasp network on crops or whole images, on CPU. Used by validation, eval, predict,
// bench (and the servo loop later). LibTorch stays behind the pimpl: including this header
// costs nothing.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "graspvs/data/augment.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/grasp_codec.h"
#include "graspvs/geometry/rectangle.h"
#include "graspvs/serve/window.h"

namespace graspvs {

// The rectangle as `graspvs predict --json` prints it (and `graspvs serve` answers):
// {"x", "y", "w", "h", "theta_deg", "corners": [[x, y] x 4]}.
nlohmann::json GraspRectJson(const GraspRect& r);

class GraspPredictor {
 public:
  // From a checkpoint file or a run folder (its best.pt); the model is rebuilt from the config
  // stored in the checkpoint. `fast` selects the inference path of serve/ (folded batch norm,
  // channels-last); otherwise the plain module runs in eval mode.
  static GraspPredictor FromCheckpoint(const std::string& path_or_run, bool fast = true);
  // An ensemble: the members' raw outputs are averaged before decoding (for grasp_fcn, each
  // cell's score and rectangle over the members, then the top cell). The members must share the
  // input (crop.window, crop.out_size) and the outputs (model.angle, model.hypotheses); the
  // test-time views are the first member's. One path is FromCheckpoint's predictor.
  static GraspPredictor FromCheckpoints(const std::vector<std::string>& paths_or_runs, bool fast = true);
  // The default model with freshly initialised (seeded) weights: for benchmarks, where the
  // weights do not change the speed.
  static GraspPredictor Untrained(bool fast = true);
  ~GraspPredictor();
  GraspPredictor(GraspPredictor&&) noexcept;
  GraspPredictor& operator=(GraspPredictor&&) noexcept;

  const CropOptions& crop() const;
  const GraspTargetCodec& codec() const;  // the raw outputs' meaning
  const TestTimeAugment& test_time() const;  // predict.*: the views Predict() averages
  void SetTestTime(const TestTimeAugment& t);  // throws OptionError on an invalid one
  const std::string& checkpoint() const;  // the first member's
  int members() const;  // models averaged: 1, or an ensemble's size
  int64_t parameters() const;  // trainable parameters (of all the members)
  // Rectangles in input pixels for n inputs laid out NHWC (normalised by ImageToInput).
  // `raw`, when given, receives the raw outputs (codec().Outputs() per input).
  std::vector<GraspRect> PredictInputs(const float* nhwc, int n, std::vector<float>* raw = nullptr);
  // One image of any size (8-bit BGR): the rectangle in that image's pixels (the mean over the
  // test-time views when the checkpoint's config asks for them).
  GraspRect Predict(const cv::Mat& bgr);
  // Median wall time (ms) of one prediction's forward (a batch of test_time().Views() inputs)
  // after warm-up, over `runs` runs.
  double MedianLatencyMs(int runs);

  struct Impl;
  explicit GraspPredictor(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspvs
