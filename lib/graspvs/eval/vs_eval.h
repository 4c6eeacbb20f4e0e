// VS evaluation: the mean squared error of the predicted velocity on test pairs, per component
// and in the paper's forms, next to the trivial predictors, plus batch-1 speed. No LibTorch.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/data/vs_batches.h"
#include "graspvs/data/vs_dataset.h"
#include "graspvs/config/config.h"

namespace graspvs {

struct VsScore {
  int64_t n = 0;
  std::array<double, 6> mse_si{};     // (m/s)^2, (rad/s)^2
  std::array<double, 6> mse_units{};  // in the network's units (model.*_scale: cm/s, deg/s)
  std::array<double, 6> zero_units{};  // MSE of always predicting 0 (the label's mean square)
  // Pairs grouped by the size of their label (|label| over the six outputs, network units:
  // below 1, 1 to 3, above 3). What a closed loop needs is the direction near zero, which the
  // overall MSE, dominated by the large displacements, does not show.
  struct Band {
    int64_t n = 0;
    double sq_err = 0, sq_label = 0;  // summed over pairs and outputs, network units
    double cosine = 0;                // summed cosine between prediction and label
    int64_t right_way = 0;            // pairs whose prediction has a positive cosine
  };
  static constexpr double kBandEdges[2] = {1, 3};
  std::array<Band, 3> bands{};
  double mse() const;                 // mean over the 6 components, network units (the loss)
  double mse_sum() const;             // summed over the 6 components, network units
  nlohmann::json ToJson() const;
};

// A batch of pairs -> one SI velocity per pair.
using VsForward = std::function<std::vector<std::array<double, 6>>(const VsBatch&)>;

// (label, prediction) of one pair, SI units.
using VsSample = std::pair<std::array<double, 6>, std::array<double, 6>>;

// Scores `pairs` (at most max_pairs of them, evenly spaced; 0: all) in batches of `batch`.
// With `samples`, also keeps about `max_samples` evenly spaced (label, prediction) pairs.
VsScore ScoreVsPairs(const VsForward& forward, const VsDataset& ds, const VsViewCache& cache,
                     const std::vector<VsPair>& pairs, const std::array<double, 2>& scale,
                     int64_t max_pairs, int batch = 32, std::vector<VsSample>* samples = nullptr,
                     int64_t max_samples = 400);

// The dataset, pairs and split a VS config gives (the same for training, resume and eval).
struct VsData {
  VsDataset ds;
  std::vector<VsPair> pairs;
  VsSplits splits;
};
VsData LoadVsData(const Config& cfg);
// splits.json of a VS run: mode, seed and sizes, checked on resume and eval (same dataset).
void WriteVsSplitSummary(const VsData& d, const std::string& path);
void CheckVsSplitSummary(const VsData& d, const std::string& path);

// The report of a VS checkpoint on the config's test pairs: {"model", "test_pairs", "mse",
// "mse_sum", "per_component", "zero_velocity_mse", "batch1_ms", "fps", ...}; writes
// vs_eval.json and a predicted-vs-true scatter per component (vs_scatter.png) into out_dir.
// With `split_summary` (a run's splits.json), first checks the dataset is the run's.
nlohmann::json EvaluateVs(const Config& cfg, const std::string& checkpoint, const std::string& out_dir,
                          const std::string& split_summary = "");

}  // namespace graspvs
