#include "graspvs/models/options.h"

namespace graspvs {

std::string ModelOptions::Validate() const {
  if (name.empty()) return "model.name must not be empty";
  if (input_size < 64) return "crop.out_size must be >= 64 for the model (it pools 32x)";
  if (!(dropout >= 0 && dropout < 1)) return "model.dropout must be in [0, 1)";
  return "";
}

}  // namespace graspvs
