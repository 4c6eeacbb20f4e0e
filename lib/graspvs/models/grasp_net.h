// The paper's grasp CNN (Ribeiro et al. 2021, Fig. 3): one 224x224 RGB image in, one grasp
// rectangle (x, y, w, h, theta) out, in normalised units (see GraspTargetCodec).
#pragma once

#include <torch/nn/module.h>

#include <string>
#include <vector>

#include "graspvs/models/options.h"
#include "graspvs/models/registry.h"
#include "graspvs/models/trunk.h"

namespace graspvs {


// grasp_cnn: the shared conv trunk (trunk.h); flatten (4,608 at 224); FC 256 + dropout; FC 256;
// linear 5. ReLU after every layer but the last.
// grasp_fcn: the same trunk, then a convolutional head over its G x G cells (6 x 6 at 224; with
// model.hypotheses 144, conv4's 12 x 12 map before the trunk's last pool, cells of 19 px):
// conv 3x3 128 + ReLU (model.head_layers such convolutions of model.head_channels), conv 1x1 to
// one rectangle and one score per cell (GraspTargetCodec's hypotheses layout, K = G x G,
// row-major; with model.angle_anchors A, A rectangles and scores per cell, rectangle k = cell * A
// + anchor). Each cell's centre is its own offset from the cell's
// middle, so the head is the same at every place of the image (translation-equivariant) where
// the paper's fully connected head must learn every place apart.
class GraspNetImpl : public torch::nn::Module {
 public:
  explicit GraspNetImpl(const ModelOptions& options = {});
  // x: [B, 3, S, S] float, RGB, values normalised by NormalizeImage. Returns [B, 5] (model.angle sincos: [B, 6]).
  torch::Tensor forward(torch::Tensor x);
  int64_t FlattenSize() const { return flatten_; }
  int64_t anchors() const { return anchors_; }  // grasp_fcn: rectangles per cell

  ConvTrunk trunk{nullptr};
  RegressionHead head{nullptr};                              // grasp_cnn
  // grasp_fcn: its head's 3x3 convolutions in order, named cell_conv (the one-layer head's name,
  // so its checkpoints load), cell_conv2, ...; then cell_out, the 1x1.
  std::vector<torch::nn::Conv2d> cell_convs;
  torch::nn::Conv2d cell_out{nullptr};
  static std::string CellConvName(size_t i) { return i == 0 ? "cell_conv" : "cell_conv" + std::to_string(i + 1); }

 private:
  torch::Tensor CellsForward(const torch::Tensor& features);

  int64_t flatten_ = 0;
  int64_t anchors_ = 1;  // grasp_fcn: model.angle_anchors
};
TORCH_MODULE(GraspNet);

// Grasp models by name ("grasp_cnn"), for configs and `graspvs info`.
const Registry<GraspNet, ModelOptions>& GraspModels();

// Trainable parameters (requires_grad), as Keras' "trainable params" counts them.
int64_t CountTrainable(const torch::nn::Module& m);

}  // namespace graspvs
