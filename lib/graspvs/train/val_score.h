// What a TrainTask::Validate() result says, without LibTorch (the apps print it).
#pragma once

#include <nlohmann/json.hpp>

namespace graspvs {

// Whether a Validate() result carries a numeric "score" (false without a validation split).
bool HasValidationScore(const nlohmann::json& val);

}  // namespace graspvs
