// Model options read from the config's model.* keys. No LibTorch, so configs and apps that only
// read them stay cheap to compile.
#pragma once

#include <cstdint>
#include <string>

namespace graspvs {

// The grasp CNN's output layout, here for the network and data/grasp_codec.h alike: one rectangle
// is 5 values (theta) or 6 (sincos); with K hypotheses, K rectangles then K scores.
inline int GraspRectDims(bool sincos) { return sincos ? 6 : 5; }
inline int GraspOutputs(int rect_dims, int hypotheses) {
  return hypotheses == 1 ? rect_dims : hypotheses * (rect_dims + 1);
}

struct ModelOptions {
  std::string name = "grasp_cnn";
  int input_size = 224;  // the crop's out_size
  double dropout = 0.5;
  std::string angle = "theta";  // theta: the paper's 5 outputs | sincos: cos 2t, sin 2t (6)
  // model.hypotheses K: 1 is the paper's one rectangle; K > 1: K rectangles and K scores
  // (GraspTargetCodec's layout), trained winner-takes-all, the top-scored one is the answer.
  int hypotheses = 1;
  // model.angle_anchors A (grasp_fcn): A rectangles and scores per cell, anchor a for the grasps
  // whose angle is nearest a * 180 / A degrees (oriented anchors), so that one cell's two grasps
  // across each other train two outputs instead of pulling one between them. 1: one per cell.
  int angle_anchors = 1;
  // grasp_fcn's head before its 1x1 output: head_layers 3x3 convolutions of head_channels each
  // (ReLU after each); 1 x 128 is the head it shipped with.
  int head_channels = 128;
  int head_layers = 1;

  int Rectangles() const { return hypotheses * angle_anchors; }  // the codec's K
  int Outputs() const;  // the network's output width (GraspOutputs of Rectangles())
  // grasp_fcn with one hypothesis per cell of conv4's map: its cells sit before the trunk's last pool.
  bool CellsBeforeLastPool() const;
  std::string Validate() const;  // empty when valid, else "model.<key> ..."
};

// The VS CNNs' options (models/vs_nets.h). Two width x height RGB images in; every model sizes
// its first fully connected layer from them, so a lower resolution (e.g. 320x180) works.
struct VsNetOptions {
  int width = 640, height = 360;
  double dropout = 0.5;
  // Model 4's correlation layer (models/correlation.h), at the conv3 feature map (1/32 of the
  // input: 20x11 at 640x360): displacements -max..max in steps of `corr_stride` feature cells
  // along x and y, (2 * max / stride + 1)^2 output channels. +-4 cells is +-128 input pixels.
  int corr_max_displacement = 4;
  int corr_stride = 2;
  // vs1 without the max-pool after conv3 (model.fine_grid): conv4's map twice as fine on each
  // side, 9x4 cells at 320x180 as the paper's at 640x360, where the pool leaves 4x1 (one row
  // cannot tell the top's flow from the bottom's: a roll or a depth change from a slide).
  bool fine_grid = false;

  int CorrelationChannels() const;
  std::string Validate() const;  // empty when valid, else "model.<key> ..."
};

// vs1..vs4: the names that select a VS model (and its own config defaults).
bool IsVsModelName(const std::string& name);

// Side of the shared conv trunk's output for an input side s (the same rule for width and
// height; models/trunk.h): conv1..conv3 with their pools, then, with `conv4`, conv4 + pool
// (without `last_pool`, conv4's map before that pool).
int64_t TrunkOutputSide(int64_t s, bool pool_after_conv3, bool conv4 = true, bool last_pool = true);

}  // namespace graspvs
