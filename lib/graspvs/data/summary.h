// The dataset summary printed by `graspvs dataset`: counts of images, rectangles, objects, crop
// instances per split and per image.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "graspvs/data/cornell.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/splits.h"

namespace graspvs {

// Images in the full CGD, for the instance-count extrapolation the summary reports.
inline constexpr int kFullCgdImages = 885;

nlohmann::json DatasetSummary(const CornellDataset& ds, const CropOptions& crops,
                              const std::vector<Splits>& splits);

// Indices (into ds.images) of the given image ids.
std::vector<int> ImageIndices(const CornellDataset& ds, const std::vector<int>& ids);

}  // namespace graspvs
