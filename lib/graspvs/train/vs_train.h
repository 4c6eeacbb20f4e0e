// Training a VS network (vs1..vs4) from a config into a run folder, or resuming one: the same
// trainer, hooks, checkpoints and run folder as the grasp network. Torch-free header.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/config/config.h"

namespace graspvs {

// Run folder: config.yaml (resolved), splits.json (mode, seed, sizes), metrics.jsonl, train.log,
// loss.png, checkpoints/{last,best}.pt (best: lowest validation MSE).
nlohmann::json TrainVs(const Config& cfg, const std::string& run_dir);
nlohmann::json ResumeVs(const std::string& run_dir, const std::vector<std::string>& overrides);

}  // namespace graspvs
