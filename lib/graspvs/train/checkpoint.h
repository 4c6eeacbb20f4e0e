// Checkpoints: model, optimiser state, learning rate, counters, the torch RNG state and the
// resolved config, in one file written atomically (temp file + rename).
#pragma once

#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <string>

#include "graspvs/train/trainer.h"

namespace graspvs {

void SaveCheckpoint(const std::string& path, torch::nn::Module& model,
                    const torch::optim::Optimizer& optimizer, const TrainState& state,
                    const std::string& config_yaml);

// The resolved config stored in a checkpoint (to rebuild its model).
std::string CheckpointConfig(const std::string& path);

// Loads the model weights; with optimizer and state also those, the learning rate and the torch
// RNG state (for resume). Throws Error naming the path on a missing or foreign file.
void LoadCheckpoint(const std::string& path, torch::nn::Module& model,
                    torch::optim::Optimizer* optimizer = nullptr, TrainState* state = nullptr);

// A --checkpoint argument: a .pt file, or a run folder (its checkpoints/best.pt).
std::string ResolveCheckpoint(const std::string& path_or_run);

}  // namespace graspvs
