#include "graspvs/models/tensor_io.h"

#include <torch/torch.h>

namespace graspvs {

torch::Tensor InputTensor(const float* nhwc, int n, int height, int width) {
  return torch::from_blob(const_cast<float*>(nhwc), {n, height, width, 3}, torch::kFloat32)
      .permute({0, 3, 1, 2});  // NCHW shape, NHWC memory: channels-last
}

std::vector<std::array<double, 6>> VelocitiesFromOutput(const torch::Tensor& output,
                                                        const std::array<double, 2>& scale) {
  TORCH_CHECK(output.dim() == 2 && output.size(1) == 6, "VS network output of shape ", output.sizes());
  const torch::Tensor v = output.to(torch::kFloat32).contiguous();
  const float* p = v.data_ptr<float>();
  std::vector<std::array<double, 6>> out(v.size(0));
  for (size_t i = 0; i < out.size(); ++i)
    for (int a = 0; a < 6; ++a) out[i][a] = p[6 * i + a] / scale[a < 3 ? 0 : 1];
  return out;
}

}  // namespace graspvs
