// Training the grasp network from a config into a run folder, or resuming one.
// Torch-free header: the app that calls it compiles in a second.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "graspvs/config/config.h"

namespace graspvs {

// Run folder: config.yaml (resolved), splits.json, metrics.jsonl, train.log, loss.png,
// checkpoints/{last,best}.pt. A folder that already holds a run is refused (resume it instead).
nlohmann::json TrainGrasp(const Config& cfg, const std::string& run_dir);
// Continues the run in run_dir from checkpoints/last.pt with its own config.yaml and splits
// (plus `overrides`, e.g. train.epochs=40). With one thread the losses repeat the
// uninterrupted run's exactly.
nlohmann::json ResumeGrasp(const std::string& run_dir, const std::vector<std::string>& overrides);

// Training throughput, data pipeline included: `steps` optimiser steps of the config's model,
// batch and loader on its dataset, timed after `warmup` steps. {"img_per_s", "batch", ...}.
nlohmann::json BenchGraspTraining(const Config& cfg, int warmup, int steps);

}  // namespace graspvs
