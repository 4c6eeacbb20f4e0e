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

// K-fold cross-validation: the units (images for IW, objects for OW) shuffled with the seed and
// dealt round-robin into K folds, so fold sizes differ by at most one unit. Every image lies in
// exactly one fold; for OW no object spans two folds.
struct Folds {
  SplitMode mode = SplitMode::kObjectWise;
  uint64_t seed = 0;
  std::vector<std::vector<int>> images;  // image ids per fold, sorted

  int size() const { return static_cast<int>(images.size()); }
};

// Checks before any training: K >= 2, K <= the number of units, OW needs z.txt, every image has
// a positive rectangle. A DataError / OptionError names what is wrong.
Folds MakeFolds(const CornellDataset& ds, SplitMode mode, int k, uint64_t seed);
// The split for fold `k`: its images are the test split; `val_fraction` of all units (at least
// one when > 0) is carved from the other folds' units, by the seed; the rest trains.
Splits FoldSplits(const CornellDataset& ds, const Folds& folds, int k, double val_fraction);
// JSON: {"mode", "seed", "folds": [[ids], ...]}, written atomically; the reader checks it
// against the dataset as ReadSplits does (known ids, each image in one fold, OW objects whole).
void WriteFolds(const Folds& folds, const std::string& path);
Folds ReadFolds(const std::string& path, const CornellDataset& ds);

}  // namespace graspvs
