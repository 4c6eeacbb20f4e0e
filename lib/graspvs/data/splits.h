// Train / val / test splits, image-wise (IW) or object-wise (OW), made on whole images before
// any augmentation so that no crop of a test image is ever trained on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspvs/data/cornell.h"

namespace graspvs {

enum class SplitMode { kImageWise, kObjectWise };

std::string ToString(SplitMode mode);  // "iw" / "ow"
SplitMode SplitModeFromString(const std::string& s);  // throws OptionError

struct SplitOptions {
  SplitMode mode = SplitMode::kImageWise;
  double train = 0.84, val = 0.01, test = 0.15;  // the paper's fractions
  uint64_t seed = 0;

  // Empty when valid, else the violated constraint in words (Ceres' Options::IsValid style).
  std::string Validate() const;
};

struct Splits {
  SplitMode mode = SplitMode::kImageWise;
  uint64_t seed = 0;
  std::vector<int> train, val, test;  // image ids, sorted

  const std::vector<int>& Get(const std::string& name) const;  // "train" / "val" / "test"
};

// Shuffles the units (images for IW, objects for OW) with the seed and deals them out:
// round(test * n) to test, round(val * n) to val, the rest to train; a split with a non-zero
// fraction gets at least one unit when n >= 3. OW needs the dataset's z.txt.
Splits MakeSplits(const CornellDataset& ds, const SplitOptions& options);

// JSON file: {"mode", "seed", "train": [ids], "val": [...], "test": [...]}. Written atomically.
void WriteSplits(const Splits& splits, const std::string& path);
// Reads a split file and checks it against the dataset: every id known, no id in two splits,
// every image in one split, and for OW no object in two splits.
Splits ReadSplits(const std::string& path, const CornellDataset& ds);

}  // namespace graspvs
