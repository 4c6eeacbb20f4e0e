#include "graspvs/eval/grasp_eval.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/summary.h"
#include "graspvs/viz/overlay.h"
#include "graspvs/data/grasp_codec.h"

namespace graspvs {

GraspForward PredictorForward(GraspPredictor& predictor) {
  return [&predictor](const float* nhwc, int n) {
    std::vector<float> raw;
    predictor.PredictInputs(nhwc, n, &raw);
    return raw;
  };
}

CropScore ScoreCrops(GraspPredictor& predictor, const CornellDataset& ds, const ImageCache& cache,
                     const std::vector<CropInstance>& index, const SuccessRule& rule, int batch_size) {
  return ScoreCrops(PredictorForward(predictor), predictor.crop(), predictor.codec(), ds, cache, index, rule,
                    batch_size);
}

CropScore ScoreCrops(const GraspForward& forward, const CropOptions& crop, const GraspTargetCodec& codec,
                     const CornellDataset& ds, const ImageCache& cache,
                     const std::vector<CropInstance>& index, const SuccessRule& rule,
                     int batch_size) {
  CropScore s;
  GraspSampling sampling;  // the plain crops, no augmentation
  sampling.crop = crop;
  sampling.codec = codec;
  std::vector<int64_t> order(index.size());
  std::iota(order.begin(), order.end(), 0);
  GraspBatch b;
  std::vector<float> raw;
  double se = 0;
  int64_t correct = 0;
  const int64_t batches = (static_cast<int64_t>(index.size()) + batch_size - 1) / batch_size;
  for (int64_t k = 0; k < batches; ++k) {
    FillGraspBatch(ds, cache, index, order, k, batch_size, sampling, &b);
    raw = forward(b.images.data(), b.size);
    const int outputs = codec.Outputs();  // b.dims per target; K rectangles and scores per input
    if (raw.size() != static_cast<size_t>(outputs) * b.size)
      throw Error("grasp evaluation: the network gives " + std::to_string(raw.size() / std::max(b.size, 1)) +
                  " outputs per input, its codec reads " + std::to_string(outputs));
    for (int i = 0; i < b.size; ++i) {
      const float* out = raw.data() + static_cast<size_t>(outputs) * i;
      const float* best = out + codec.Best(out) * b.dims;  // the answer's rectangle
      for (int j = 0; j < b.dims; ++j) se += std::pow(best[j] - b.targets[b.dims * i + j], 2);
      const CropInstance& in = index[b.instances[i]];
      const GraspRect rect = codec.Decode(best);
      correct += MatchGrasp(ToCorners(rect), CropLabels(ds.images[in.image], in, crop), rule).success;
    }
  }
  s.n = static_cast<int64_t>(index.size());
  if (s.n > 0) {
    s.loss = se / (static_cast<double>(b.dims) * s.n);
    s.accuracy = static_cast<double>(correct) / s.n;
  }
  return s;
}

std::vector<ImageScore> ScoreImages(GraspPredictor& predictor, const CornellDataset& ds,
                                    const ImageCache& cache, const std::vector<int>& image_indices,
                                    const SuccessRule& rule) {
  return ScoreImages([&predictor](const cv::Mat& bgr) { return predictor.Predict(bgr); }, ds, cache,
                     image_indices, rule);
}

std::vector<ImageScore> ScoreImages(const ImageGrasp& detect, const CornellDataset& ds,
                                    const ImageCache& cache, const std::vector<int>& image_indices,
                                    const SuccessRule& rule) {
  std::vector<ImageScore> out;
  out.reserve(image_indices.size());
  for (int i : image_indices) {
    ImageScore s;
    s.image = i;
    s.pred = detect(cache.Get(i));
    s.match = MatchGrasp(ToCorners(s.pred), ds.images.at(i).positives, rule);
    out.push_back(s);
  }
  return out;
}

cv::Mat ImageOverlay(const CornellDataset& ds, const ImageCache& cache, const ImageScore& s,
                     const InputWindow* window, int side) {
  const CornellImage& im = ds.images.at(s.image);
  cv::Mat img = cache.Get(s.image).clone();
  for (const auto& c : im.positives) DrawGrasp(img, c, kLabelColor, 1);
  DrawGrasp(img, ToCorners(s.pred), kPredColor, 2);
  double scale = 0.7;
  if (window) {
    cv::resize(img(cv::Rect(window->ox, window->oy, window->side, window->side)), img, cv::Size(side, side), 0, 0,
               cv::INTER_AREA);
    scale = 0.45;
  }
  char jac[16];
  std::snprintf(jac, sizeof jac, "%.2f", s.match.best_jaccard);
  Caption(img, "pcd" + std::to_string(im.id) + (s.match.success ? " ok" : " miss") + " J=" + jac, scale);
  return img;
}

nlohmann::json EvaluateGrasp(GraspPredictor& predictor, const GraspTrainConfig& cfg,
                             const CornellDataset& ds, const ImageCache& cache,
                             const Splits& splits, const std::string& out_dir) {
  const std::vector<int> test = ImageIndices(ds, splits.test);
  const auto t0 = std::chrono::steady_clock::now();
  const auto index = BuildCropIndex(ds, test, predictor.crop());
  spdlog::info("eval: {} test images, {} augmented instances ({} split)", test.size(),
               index.size(), ToString(splits.mode));
  const CropScore inst = ScoreCrops(predictor, ds, cache, index, cfg.eval.rule);

  // Whole images, through predict's own window rule: no label decides where to look.
  const std::vector<ImageScore> scores = ScoreImages(predictor, ds, cache, test, cfg.eval.rule);
  int correct = 0;
  double jaccard_sum = 0;
  std::vector<cv::Mat> tiles;
  std::filesystem::create_directories(out_dir);
  for (size_t k = 0; k < scores.size(); ++k) {
    correct += scores[k].match.success;
    jaccard_sum += scores[k].match.best_jaccard;
    if (static_cast<int>(k) < cfg.eval.overlays) {
      const cv::Mat img = ImageOverlay(ds, cache, scores[k]);
      WriteImage(out_dir + "/pcd" + std::to_string(ds.images[scores[k].image].id) + ".png", img);
      cv::Mat small;
      cv::resize(img, small, {320, 240}, 0, 0, cv::INTER_AREA);
      tiles.push_back(small);
    }
  }
  if (!tiles.empty()) WriteImage(out_dir + "/overlays.png", Montage(tiles, 4));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double latency = predictor.MedianLatencyMs(cfg.eval.latency_runs);
  const double n_img = std::max<size_t>(test.size(), 1);
  return {
      {"split", ToString(splits.mode)},
      {"checkpoint", predictor.checkpoint()},
      {"rule", {{"max_angle_deg", cfg.eval.rule.max_angle_deg}, {"min_jaccard", cfg.eval.rule.min_jaccard}}},
      {"instances", {{"count", inst.n}, {"accuracy", inst.accuracy}, {"loss", inst.loss}}},
      {"images", {{"count", test.size()}, {"accuracy", correct / n_img}, {"mean_best_jaccard", jaccard_sum / n_img}}},
      {"latency_ms", latency},
      {"test_time_views", predictor.test_time().Views()},
      {"fps", 1000.0 / latency},
      {"seconds", seconds},
      {"overlays", out_dir},
  };
}

}  // namespace graspvs
