// Internal: VsPredictor's state, for the library's torch-side code (loading a checkpoint,
// validation during training: anything that has a VsNetImpl and wants a predictor over it).
#pragma once

#include <torch/torch.h>

#include <functional>
#include <memory>
#include <string>

#include "graspvs/models/vs_nets.h"
#include "graspvs/serve/vs_predictor.h"

namespace graspvs {

struct VsPredictor::Impl {
  std::shared_ptr<VsNetImpl> model;
  VsNetOptions options;
  std::string name, checkpoint;
  std::array<double, 2> scale{1, 1};  // network output per m/s and per rad/s (model.*_scale)
  std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)> forward;  // eval-mode forward
};

// A predictor over `model` (switched to eval mode). fast: serve/vs_engine.h's path, which
// snapshots the weights now; otherwise the module itself runs (no copy: later weight changes
// are seen). `options` must be the ones the model was built with.
// `scale`: the network's output per m/s and per rad/s (model.*_scale), so that predictions come
// out in SI units.
VsPredictor MakeVsPredictor(std::shared_ptr<VsNetImpl> model, const std::string& name, const VsNetOptions& options,
                            bool fast, const std::array<double, 2>& scale = {1, 1});

}  // namespace graspvs
