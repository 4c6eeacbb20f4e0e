// The networks' tensors in and out: NHWC floats as data/ lays them out (ImageToInput) seen as
// NCHW, and a VS network's outputs back in SI units. One place for both, shared by serving,
// evaluation and training.
#pragma once

#include <torch/types.h>

#include <array>
#include <vector>

namespace graspvs {

// n images of height x width, NHWC floats -> an [n, 3, height, width] tensor in channels-last
// memory, without a copy (the tensor borrows `nhwc`).
torch::Tensor InputTensor(const float* nhwc, int n, int height, int width);

// A VS network's [n, 6] output in its units (model.*_scale per m/s and per rad/s) -> n
// velocities [vx, vy, vz, wx, wy, wz] in m/s and rad/s.
std::vector<std::array<double, 6>> VelocitiesFromOutput(const torch::Tensor& output,
                                                        const std::array<double, 2>& scale);

}  // namespace graspvs
