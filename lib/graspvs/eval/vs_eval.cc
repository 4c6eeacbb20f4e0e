#include "graspvs/eval/vs_eval.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/viz/plot.h"
#include "graspvs/models/catalog.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/config/vs_config.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {
const char* kComponents[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
}

double VsScore::mse() const {
  double s = 0;
  for (double v : mse_units) s += v;
  return s / 6;
}

double VsScore::mse_sum() const { return 6 * mse(); }

nlohmann::json VsScore::ToJson() const {
  nlohmann::json per;
  double zero = 0;
  for (int a = 0; a < 6; ++a) {
    per[kComponents[a]] = {{"mse", mse_units[a]}, {"rmse_si", std::sqrt(mse_si[a])},
                           {"zero_velocity_mse", zero_units[a]}};
    zero += zero_units[a] / 6;
  }
  nlohmann::json bands_json = nlohmann::json::array();
  // Band names from the edges, so that the two cannot disagree.
  char names[3][32];
  std::snprintf(names[0], sizeof names[0], "below %g", kBandEdges[0]);
  std::snprintf(names[1], sizeof names[1], "%g to %g", kBandEdges[0], kBandEdges[1]);
  std::snprintf(names[2], sizeof names[2], "above %g", kBandEdges[1]);
  for (int b = 0; b < 3; ++b) {
    const Band& d = bands[b];
    const double pairs = std::max<int64_t>(d.n, 1);
    bands_json.push_back({{"label_norm", names[b]}, {"pairs", d.n}, {"mse", d.sq_err / (6 * pairs)},
                          {"zero_velocity_mse", d.sq_label / (6 * pairs)}, {"mean_cosine", d.cosine / pairs},
                          {"right_way", d.right_way / pairs}});
  }
  return {{"pairs", n}, {"mse", mse()}, {"mse_sum", mse_sum()}, {"zero_velocity_mse", zero}, {"per_component", per},
          {"by_label_norm", bands_json}};
}

VsScore ScoreVsPairs(const VsForward& forward, const VsDataset& ds, const VsViewCache& cache,
                     const std::vector<VsPair>& pairs, const std::array<double, 2>& scale,
                     int64_t max_pairs, int batch, std::vector<VsSample>* samples, int64_t max_samples) {
  std::vector<int64_t> order;
  const auto n = static_cast<int64_t>(pairs.size());
  const int64_t m = max_pairs > 0 ? std::min(n, max_pairs) : n;
  for (int64_t i = 0; i < m; ++i) order.push_back(i * n / m);  // evenly spaced
  const int64_t every = std::max<int64_t>(1, m / std::max<int64_t>(1, max_samples));
  VsScore s;
  VsBatch b;
  for (int64_t begin = 0; begin < m; begin += batch) {
    const int64_t end = std::min<int64_t>(begin + batch, m);
    FillVsBatch(ds, cache, pairs, order, begin, end, scale, &b);
    const auto v = forward(b);
    for (int i = 0; i < b.size; ++i) {
      const auto label = PairLabel(ds, pairs[order[begin + i]]);
      if (samples && (begin + i) % every == 0) samples->emplace_back(label, v[i]);
      double sq_err = 0, sq_label = 0, sq_pred = 0, dot = 0;
      for (int a = 0; a < 6; ++a) {
        if (!std::isfinite(v[i][a])) throw Error("the model predicted a non-finite velocity");
        const double k = scale[a < 3 ? 0 : 1], e = v[i][a] - label[a];
        s.mse_si[a] += e * e;
        s.mse_units[a] += e * e * k * k;
        s.zero_units[a] += label[a] * label[a] * k * k;
        sq_err += e * e * k * k, sq_label += label[a] * label[a] * k * k;
        sq_pred += v[i][a] * v[i][a] * k * k, dot += v[i][a] * label[a] * k * k;
      }
      const double norm = std::sqrt(sq_label);
      VsScore::Band& band = s.bands[norm < VsScore::kBandEdges[0] ? 0 : norm < VsScore::kBandEdges[1] ? 1 : 2];
      const double cosine = sq_pred > 0 && sq_label > 0 ? dot / std::sqrt(sq_pred * sq_label) : 0;
      ++band.n, band.sq_err += sq_err, band.sq_label += sq_label, band.cosine += cosine;
      band.right_way += cosine > 0;
    }
  }
  s.n = m;
  for (int a = 0; a < 6; ++a)
    if (m > 0) s.mse_si[a] /= m, s.mse_units[a] /= m, s.zero_units[a] /= m;
  return s;
}

VsData LoadVsData(const Config& cfg) {
  const VsTrainConfig v = ReadVsTrainConfig(cfg);
  VsData d;
  d.ds = LoadVsDataset(v.data_root);
  d.pairs = BuildPairs(d.ds, v.seed);
  try {
    d.splits = SplitVsPairs(d.ds, d.pairs, v.split);
  } catch (const OptionError& e) {
    throw ConfigError(cfg.Where("data.split") + ": " + e.what());
  }
  return d;
}

namespace {
nlohmann::json SplitSummary(const VsData& d) {
  return {{"mode", ToString(d.splits.mode)}, {"root", d.ds.root},
          {"scenes", d.ds.scenes.size()},    {"views", d.ds.NumViews()},
          {"pairs", d.pairs.size()},         {"train", d.splits.train.size()},
          {"val", d.splits.val.size()},      {"test", d.splits.test.size()},
          {"val_scenes", d.splits.val_scenes}, {"test_scenes", d.splits.test_scenes}};
}
}  // namespace

void WriteVsSplitSummary(const VsData& d, const std::string& path) {
  std::ofstream f(path);
  f << SplitSummary(d).dump(1) << "\n";
  if (!f) throw Error(path + ": cannot write");
}

void CheckVsSplitSummary(const VsData& d, const std::string& path) {
  std::ifstream f(path);
  if (!f) throw DataError(path + ": missing (the run's split summary)");
  nlohmann::json stored;
  try {
    stored = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  const nlohmann::json now = SplitSummary(d);
  for (const char* key : {"mode", "scenes", "views", "pairs", "train", "val", "test", "test_scenes"})
    if (stored.value(key, nlohmann::json()) != now[key])
      throw DataError(path + ": the dataset in " + d.ds.root + " changed since this run was made (" + key + ": " +
                      stored.value(key, nlohmann::json()).dump() + " then, " + now[key].dump() + " now)");
}

nlohmann::json EvaluateVs(const Config& cfg, const std::string& checkpoint, const std::string& out_dir,
                          const std::string& split_summary) {
  const VsTrainConfig v = ReadVsTrainConfig(cfg);
  const VsData data = LoadVsData(cfg);
  if (!split_summary.empty()) CheckVsSplitSummary(data, split_summary);
  if (data.splits.test.empty()) throw DataError(data.ds.root + ": the test split has no pair");
  VsPredictor predictor = VsPredictor::FromCheckpoint(checkpoint);
  if (predictor.options().width != v.model.width || predictor.options().height != v.model.height ||
      predictor.name() != v.model_name)
    throw OptionError(checkpoint + ": holds " + predictor.name() + " at " + std::to_string(predictor.options().width) +
                      "x" + std::to_string(predictor.options().height) + ", the config says " + v.model_name +
                      " at " + std::to_string(v.model.width) + "x" + std::to_string(v.model.height));
  const VsViewCache cache(data.ds, v.model.width, v.model.height);
  const VsForward forward = [&](const VsBatch& b) {
    return predictor.PredictInputs(b.desired.data(), b.current.data(), b.size);
  };
  std::vector<VsSample> samples;
  const VsScore score =
      ScoreVsPairs(forward, data.ds, cache, data.splits.test, v.scale, v.eval_max_pairs, 32, &samples);
  const double ms = predictor.MedianLatencyMs(v.latency_runs);
  nlohmann::json report = score.ToJson();
  report["model"] = v.model_name;
  report["parameters"] = predictor.parameters();  // at this input size (the paper's: 640x360)
  report["paper_parameters"] = PaperParameterCount(v.model_name);
  report["input"] = std::to_string(v.model.width) + "x" + std::to_string(v.model.height);
  report["split"] = ToString(v.split.mode);
  report["test_scenes"] = data.splits.test_scenes;
  report["checkpoint"] = predictor.checkpoint();
  report["units"] = "network units: cm/s and deg/s at the default model.*_scale; rmse_si in m/s, rad/s";
  report["batch1_ms"] = ms;
  report["fps"] = 1000.0 / ms;

  // Predicted against true, per component: a picture says more than six numbers.
  fs::create_directories(out_dir);
  std::vector<cv::Mat> tiles;
  std::vector<Series> series(6);
  for (const auto& [t, p] : samples)
    for (int a = 0; a < 6; ++a) {
      const double k = v.scale[a < 3 ? 0 : 1];
      series[a].x.push_back(t[a] * k);
      series[a].y.push_back(p[a] * k);
    }
  for (int a = 0; a < 6; ++a) {
    series[a].name = kComponents[a];
    series[a].line = false;
    double lo = 0, hi = 0;
    for (double x : series[a].x) lo = std::min(lo, x), hi = std::max(hi, x);
    Series diagonal{"ideal", {lo, hi}, {lo, hi}, cv::Scalar(0, 160, 0)};
    PlotOptions po;
    po.title = std::string(kComponents[a]) + ": predicted vs true (" + (a < 3 ? "cm/s" : "deg/s") + ")";
    po.x_label = "true";
    po.y_label = "predicted";
    po.width = 420;
    po.height = 360;
    tiles.push_back(PlotSeries({series[a], diagonal}, po));
  }
  cv::Mat row1, row2, sheet;
  cv::hconcat(std::vector<cv::Mat>(tiles.begin(), tiles.begin() + 3), row1);
  cv::hconcat(std::vector<cv::Mat>(tiles.begin() + 3, tiles.end()), row2);
  cv::vconcat(row1, row2, sheet);
  cv::imwrite(out_dir + "/vs_scatter.png", sheet);
  std::ofstream(out_dir + "/vs_eval.json") << report.dump(1) << "\n";
  return report;
}

}  // namespace graspvs
