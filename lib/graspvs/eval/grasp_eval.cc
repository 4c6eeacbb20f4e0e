#include "graspvs/eval/grasp_eval.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "graspvs/data/summary.h"
#include "graspvs/eval/overlay.h"
#include "graspvs/models/grasp_codec.h"

namespace graspvs {

CropScore ScoreCrops(GraspPredictor& predictor, const CornellDataset& ds, const ImageCache& cache,
                     const std::vector<CropInstance>& index, const SuccessRule& rule,
                     int batch_size) {
  CropScore s;
  const CropOptions& crop = predictor.crop();
  std::vector<int64_t> order(index.size());
  std::iota(order.begin(), order.end(), 0);
  GraspBatch b;
  std::vector<float> raw;
  double se = 0;
  int64_t correct = 0;
  const int64_t batches = (static_cast<int64_t>(index.size()) + batch_size - 1) / batch_size;
  for (int64_t k = 0; k < batches; ++k) {
    FillGraspBatch(ds, cache, index, order, k, batch_size, crop, &b);
    const auto rects = predictor.PredictInputs(b.images.data(), b.size, &raw);
    for (int i = 0; i < b.size; ++i) {
      for (int j = 0; j < 5; ++j) se += std::pow(raw[5 * i + j] - b.targets[5 * i + j], 2);
      const CropInstance& in = index[b.instances[i]];
      correct += MatchGrasp(ToCorners(rects[i]), CropLabels(ds.images[in.image], in, crop), rule).success;
    }
  }
  s.n = static_cast<int64_t>(index.size());
  if (s.n > 0) {
    s.loss = se / (5.0 * s.n);
    s.accuracy = static_cast<double>(correct) / s.n;
  }
  return s;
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
  int correct = 0;
  double jaccard_sum = 0;
  std::vector<cv::Mat> tiles;
  std::filesystem::create_directories(out_dir);
  for (size_t k = 0; k < test.size(); ++k) {
    const CornellImage& im = ds.images[test[k]];
    const GraspRect r = predictor.Predict(cache.Get(test[k]));
    const GraspMatch m = MatchGrasp(ToCorners(r), im.positives, cfg.eval.rule);
    correct += m.success;
    jaccard_sum += m.best_jaccard;
    if (static_cast<int>(k) < cfg.eval.overlays) {
      cv::Mat img = cache.Get(test[k]).clone();
      for (const auto& c : im.positives) DrawGrasp(img, c, kLabelColor, 1);
      DrawGrasp(img, ToCorners(r), kPredColor, 2);
      const std::string caption = "pcd" + std::to_string(im.id) + (m.success ? " ok" : " miss") +
                                  " J=" + std::to_string(m.best_jaccard).substr(0, 4);
      Caption(img, caption, 0.7);
      WriteImage(out_dir + "/pcd" + std::to_string(im.id) + ".png", img);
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
      {"fps", 1000.0 / latency},
      {"seconds", seconds},
      {"overlays", out_dir},
  };
}

}  // namespace graspvs
