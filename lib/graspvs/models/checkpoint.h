// The checkpoint file: one LibTorch archive holding the model's weights, the optimiser's state,
// a metadata record and the resolved config. Reading it lives here, beside the models, so that
// serving and evaluation need nothing of the trainer; writing it (and restoring the optimiser)
// is the trainer's (train/checkpoint.h).
#pragma once

#include <torch/nn/module.h>
#include <torch/serialize/input-archive.h>

#include <cstdint>
#include <string>

#include "graspvs/models/checkpoint_meta.h"

namespace graspvs {

// A checkpoint opened for reading, its metadata checked. Throws Error naming the path on a
// missing file, a file that is not a LibTorch archive, or one that is not a graspvs checkpoint.
// Its tensors are read onto `device` (the CPU unless a trainer on another device resumes), so
// a checkpoint written on a GPU reads anywhere.
struct CheckpointFile {
  std::string path;
  torch::serialize::InputArchive archive;
  CheckpointMeta meta;
};
CheckpointFile OpenCheckpoint(const std::string& path, const torch::Device& device = torch::kCPU);

// A CRC-32 over the names and bytes of a model's parameters and buffers: saved in the metadata
// ("weights_crc32") and checked on every load, so damaged weight bytes (which LibTorch's archive
// reader does not notice) are an error, not a model that predicts garbage.
uint32_t WeightsCrc32(const torch::nn::Module& model);

// The resolved config stored in a checkpoint (to rebuild its model). Readers that also load the
// weights open the file once and pass it to both.
std::string CheckpointConfig(const std::string& path);
std::string CheckpointConfig(CheckpointFile& file);

// Loads the model weights (nothing else), read onto `device` (the model's). Throws Error naming
// the path when they do not fit.
void LoadCheckpointWeights(const std::string& path, torch::nn::Module& model,
                           const torch::Device& device = torch::kCPU);
void LoadCheckpointWeights(CheckpointFile& file, torch::nn::Module& model);

// A --checkpoint argument: a .pt file, or a run folder (its checkpoints/best.pt). An ensemble's
// run folder is an Error that names its members: it is not one model.
std::string ResolveCheckpoint(const std::string& path_or_run);

}  // namespace graspvs
