// Writing checkpoints, and restoring a run from one: model, optimiser state, learning rate,
// counters, the torch RNG state and the resolved config, in one file written atomically (temp
// file + rename). Reading a checkpoint's weights and config alone: models/checkpoint.h.
#pragma once

#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <string>

#include "graspvs/models/checkpoint.h"
#include "graspvs/train/trainer.h"

namespace graspvs {

void SaveCheckpoint(const std::string& path, torch::nn::Module& model,
                    const torch::optim::Optimizer& optimizer, const TrainState& state,
                    const std::string& config_yaml);

// Loads the model weights, the optimiser's state and learning rate, the counters and the torch
// RNG state (for resume), the tensors onto `device` (train.device; the model is already there).
// Throws Error naming the path on a missing or foreign file.
void RestoreCheckpoint(const std::string& path, torch::nn::Module& model,
                       torch::optim::Optimizer& optimizer, TrainState& state,
                       const torch::Device& device = torch::kCPU);

}  // namespace graspvs
