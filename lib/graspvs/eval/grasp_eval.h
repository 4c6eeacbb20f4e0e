// Grasp evaluation by the Cornell rule, the paper's way (over the augmented test instances)
// and over whole test images (as `graspvs predict` sees them), plus latency and overlays.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/data/cornell.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/splits.h"
#include "graspvs/geometry/rectangle.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/config/grasp_config.h"

namespace graspvs {

struct CropScore {
  double loss = 0;      // MSE of the raw outputs against the encoded targets (the training loss)
  double accuracy = 0;  // share of instances correct by the rule, against all their labels
  int64_t n = 0;
};

// The network as evaluation sees it: n inputs laid out NHWC (ImageToInput) -> codec.Outputs() raw
// outputs per input. A predictor gives one (PredictorForward); so does a model under training.
using GraspForward = std::function<std::vector<float>(const float* nhwc, int n)>;
GraspForward PredictorForward(GraspPredictor& predictor);

// The augmented instances `index` cut as `crop`, the outputs read by `codec`.
CropScore ScoreCrops(const GraspForward& forward, const CropOptions& crop, const GraspTargetCodec& codec,
                     const CornellDataset& ds, const ImageCache& cache,
                     const std::vector<CropInstance>& index, const SuccessRule& rule,
                     int batch_size = 64);
CropScore ScoreCrops(GraspPredictor& predictor, const CornellDataset& ds, const ImageCache& cache,
                     const std::vector<CropInstance>& index, const SuccessRule& rule,
                     int batch_size = 64);

// One whole image scored through predict's window rule (no label decides where to look).
struct ImageScore {
  int image = 0;   // index into ds.images
  GraspRect pred;  // in the image's pixels
  GraspMatch match;
};
// A whole image (8-bit BGR) -> the grasp in its pixels: GraspPredictor::Predict, or any detector.
using ImageGrasp = std::function<GraspRect(const cv::Mat& bgr)>;
std::vector<ImageScore> ScoreImages(const ImageGrasp& detect, const CornellDataset& ds,
                                    const ImageCache& cache, const std::vector<int>& image_indices,
                                    const SuccessRule& rule);
std::vector<ImageScore> ScoreImages(GraspPredictor& predictor, const CornellDataset& ds,
                                    const ImageCache& cache, const std::vector<int>& image_indices,
                                    const SuccessRule& rule);
// The image with its labels (blue) and the prediction (red), captioned "pcdN ok|miss J=...";
// with `window`, only that part of it (the network's view), resized to `side` px.
cv::Mat ImageOverlay(const CornellDataset& ds, const ImageCache& cache, const ImageScore& s,
                     const InputWindow* window = nullptr, int side = 0);

// The full report: {"split", "instances": {...}, "images": {...}, "latency_ms", ...}. Writes
// overlay PNGs (prediction red, labels blue) of `cfg.eval.overlays` test images to out_dir.
nlohmann::json EvaluateGrasp(GraspPredictor& predictor, const GraspTrainConfig& cfg,
                             const CornellDataset& ds, const ImageCache& cache,
                             const Splits& splits, const std::string& out_dir);

}  // namespace graspvs
