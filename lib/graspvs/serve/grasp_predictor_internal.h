// Internal: GraspPredictor's state, for the library's torch-side code (the trainer builds a
// predictor over the model it is training).
#pragma once

#include <torch/torch.h>

#include <functional>
#include <vector>

#include "graspvs/data/augment.h"
#include "graspvs/data/grasp_codec.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/serve/grasp_predictor.h"

namespace graspvs {

struct GraspPredictor::Impl {
  GraspNet model{nullptr};
  std::vector<GraspNet> more;  // an ensemble's other members (forward averages them all)
  CropOptions crop;
  GraspTargetCodec codec;
  TestTimeAugment tta;  // predict.*
  std::string checkpoint;
  std::function<torch::Tensor(const torch::Tensor&)> forward;  // eval-mode forward
};

// A predictor that runs `model` as it is (eval mode, no copy): for validation during training.
GraspPredictor PlainPredictor(GraspNet model, const CropOptions& crop, const GraspTargetCodec& codec);

}  // namespace graspvs
