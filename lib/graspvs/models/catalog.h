// What `graspvs info` reports: trainable parameter counts of every registered model, next to
// the paper's. Torch-free header.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace graspvs {

// Name -> trainable parameters, for each model built at its default options.
std::map<std::string, int64_t> TrainableParameterCounts();
// The paper's count for a model name, 0 if it gives none.
int64_t PaperParameterCount(const std::string& name);

}  // namespace graspvs
