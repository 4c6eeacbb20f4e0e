#include "graspvs/models/options.h"

#include <utility>

namespace graspvs {

std::string ModelOptions::Validate() const {
  if (name.empty()) return "model.name must not be empty";
  if (input_size < 64) return "crop.out_size must be >= 64 for the model (it pools 32x)";
  if (!(dropout >= 0 && dropout < 1)) return "model.dropout must be in [0, 1)";
  if (angle != "theta" && angle != "sincos") return "model.angle must be theta or sincos";
  if (name == "grasp_fcn") {
    const int64_t g = TrunkOutputSide(input_size, false);
    const int64_t fine = TrunkOutputSide(input_size, false, true, false);
    if (g < 2) return "crop.out_size must be >= 96 for grasp_fcn (at least 2 x 2 cells), got " + std::to_string(input_size);
    if (hypotheses != g * g && !CellsBeforeLastPool())
      return "model.hypotheses must be " + std::to_string(g * g) + " or " + std::to_string(fine * fine) +
             " for grasp_fcn (its " + std::to_string(g) + " x " + std::to_string(g) + " cells at crop.out_size " +
             std::to_string(input_size) + ", or " + std::to_string(fine) + " x " + std::to_string(fine) +
             " before the trunk's last pool), got " + std::to_string(hypotheses);
    if (angle_anchors < 1 || angle_anchors > 8) return "model.angle_anchors must be in [1, 8]";
    if (head_channels < 8 || head_channels > 1024) return "model.head_channels must be in [8, 1024]";
    if (head_layers < 1 || head_layers > 4) return "model.head_layers must be in [1, 4]";
  } else if (head_channels != 128 || head_layers != 1) {
    return "model.head_channels and model.head_layers need model.name grasp_fcn (its cells), got " + name;
  } else if (hypotheses < 1 || hypotheses > 16) {
    return "model.hypotheses must be in [1, 16]";
  } else if (angle_anchors != 1) {
    return "model.angle_anchors needs model.name grasp_fcn (its cells), got " + name;
  }
  return "";
}

bool ModelOptions::CellsBeforeLastPool() const {
  const int64_t fine = TrunkOutputSide(input_size, false, true, false);
  return name == "grasp_fcn" && hypotheses == fine * fine;
}

int ModelOptions::Outputs() const { return GraspOutputs(GraspRectDims(angle == "sincos"), Rectangles()); }

}  // namespace graspvs

namespace graspvs {

int64_t TrunkOutputSide(int64_t s, bool pool_after_conv3, bool conv4, bool last_pool) {
  auto conv = [](int64_t s, int k, int stride, int pad) { return (s + 2 * pad - k) / stride + 1; };
  s = conv(s, 3, 2, 1) / 2;
  s = conv(s, 3, 2, 1) / 2;
  s = conv(s, 3, 1, 1);
  if (pool_after_conv3) s /= 2;
  if (!conv4) return s;
  s = conv(s, 3, 1, 0);
  return last_pool ? s / 2 : s;
}

bool IsVsModelName(const std::string& n) {
  return n.size() == 3 && n.rfind("vs", 0) == 0 && n[2] >= '1' && n[2] <= '4';
}

int VsNetOptions::CorrelationChannels() const {
  const int side = 2 * (corr_max_displacement / corr_stride) + 1;
  return side * side;
}

std::string VsNetOptions::Validate() const {
  // Every VS model ends in conv4 (3x3, no pad) + pool over a map of 1/32 of the input.
  for (const auto& [key, s] : {std::pair<const char*, int>{"width", width}, {"height", height}})
    if (s < 1 || TrunkOutputSide(s, !fine_grid, true) < 1) {
      int min = 1;
      while (TrunkOutputSide(min, !fine_grid, true) < 1) ++min;
      return std::string("model.") + key + " must be >= " + std::to_string(min) + " (got " +
             std::to_string(s) + ": no features would be left after conv4 and its pool)";
    }
  if (!(dropout >= 0 && dropout < 1)) return "model.dropout must be in [0, 1)";
  if (corr_stride < 1) return "model.corr_stride must be >= 1";
  if (corr_max_displacement < 0) return "model.corr_max_displacement must be >= 0";
  if (corr_max_displacement % corr_stride != 0)
    return "model.corr_max_displacement must be a multiple of model.corr_stride (" +
           std::to_string(corr_max_displacement) + " vs " + std::to_string(corr_stride) + ")";
  return "";
}

}  // namespace graspvs
