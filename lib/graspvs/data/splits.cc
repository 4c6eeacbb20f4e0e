#include "graspvs/data/splits.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/common/rng.h"

namespace graspvs {

std::string ToString(SplitMode mode) { return mode == SplitMode::kImageWise ? "iw" : "ow"; }

SplitMode SplitModeFromString(const std::string& s) {
  if (s == "iw" || s == "image-wise" || s == "image") return SplitMode::kImageWise;
  if (s == "ow" || s == "object-wise" || s == "object") return SplitMode::kObjectWise;
  throw OptionError("split mode must be 'iw' or 'ow', got '" + s + "'");
}

std::string SplitOptions::Validate() const {
  for (auto [name, f] : {std::pair{"train", train}, {"val", val}, {"test", test}})
    if (!(f >= 0 && f <= 1)) return "data." + std::string(name) + "_fraction must be in [0, 1]";
  if (!(train > 0)) return "data.train_fraction must be > 0";
  if (std::fabs(train + val + test - 1.0) > 1e-6)
    return "data.train_fraction + data.val_fraction + data.test_fraction must sum to 1";
  return "";
}

const std::vector<int>& Splits::Get(const std::string& name) const {
  if (name == "train") return train;
  if (name == "val") return val;
  if (name == "test") return test;
  throw OptionError("split must be train, val or test, got '" + name + "'");
}

namespace {

// Unit key of an image: its id (IW) or its object (OW).
int UnitOf(const CornellImage& im, SplitMode mode) {
  return mode == SplitMode::kImageWise ? im.id : im.object_id;
}

// The one check of a split or folds file against the dataset: every image id is in it, exactly
// once, and (object-wise) no object spans two groups. `groups`: (name, ids), e.g. ("train", ...).
void CheckPartition(const std::string& path, const CornellDataset& ds, SplitMode mode,
                    const std::vector<std::pair<std::string, const std::vector<int>*>>& groups) {
  std::map<int, std::string> where;  // image id -> group
  std::map<int, std::string> object_where;
  for (const auto& [name, ids] : groups) {
    for (int id : *ids) {
      const int idx = ds.IndexOf(id);
      if (idx < 0)
        throw DataError(path + ": image " + std::to_string(id) + " (" + name + ") is not in the dataset at " + ds.root);
      if (!where.emplace(id, name).second)
        throw DataError(path + ": image " + std::to_string(id) + " is in both " + where[id] + " and " + name);
      if (mode == SplitMode::kObjectWise) {
        const int obj = ds.images[idx].object_id;
        auto [it, fresh] = object_where.emplace(obj, name);
        if (!fresh && it->second != name)
          throw DataError(path + ": object " + std::to_string(obj) + " is in both " + it->second + " and " + name +
                          " (object-wise)");
      }
    }
  }
  if (where.size() != ds.images.size())
    throw DataError(path + ": covers " + std::to_string(where.size()) + " of the " +
                    std::to_string(ds.images.size()) + " images at " + ds.root);
}

// A list of image ids, each an integer in int's range: nlohmann's get<std::vector<int>>() would
// convert 1e55 to int, which is undefined behaviour (found by fuzz_splits).
std::vector<int> IdList(const nlohmann::json& j, const std::string& path, const std::string& what) {
  if (!j.is_array()) throw ParseError(path, 0, what + " must be a list of image ids");
  std::vector<int> ids;
  for (const auto& v : j) {
    if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > 99999999)
      throw ParseError(path, 0, what + ": '" + v.dump() + "' is not an image id");
    ids.push_back(static_cast<int>(v.get<int64_t>()));
  }
  return ids;
}

uint64_t SeedOf(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json& v = j.at("seed");
  if (!v.is_number_unsigned()) throw ParseError(path, 0, "seed must be a non-negative integer, got " + v.dump());
  return v.get<uint64_t>();
}

nlohmann::json ReadPartitionFile(const std::string& path, const char* what) {
  try {
    return ReadJsonFile(path);
  } catch (const ParseError&) {
    throw ParseError(path, 0, std::string("not a ") + what + " (not JSON)");
  } catch (const Error&) {
    throw ParseError(path, 0, std::string("cannot open ") + what);
  }
}

}  // namespace

Splits MakeSplits(const CornellDataset& ds, const SplitOptions& options) {
  if (const std::string why = options.Validate(); !why.empty()) throw OptionError(why);
  // Units: an image each (IW) or an object each (OW); every unit lists its image ids.
  std::map<int, std::vector<int>> units;
  for (const auto& im : ds.images) {
    if (options.mode == SplitMode::kObjectWise && im.object_id < 0)
      throw DataError(ds.root + ": object-wise split needs z.txt (image_id object_id category)");
    units[UnitOf(im, options.mode)].push_back(im.id);
  }
  std::vector<int> keys;
  for (const auto& [k, _] : units) keys.push_back(k);
  Rng rng(options.seed);
  rng.Shuffle(keys);

  const int n = static_cast<int>(keys.size());
  auto count = [n](double f) {
    int c = static_cast<int>(std::lround(f * n));
    return (f > 0 && c == 0 && n >= 3) ? 1 : c;
  };
  const int n_test = count(options.test), n_val = count(options.val);
  if (n_test + n_val >= n)
    throw DataError(ds.root + ": " + std::to_string(n) + " " +
                    (options.mode == SplitMode::kImageWise ? "images" : "objects") +
                    " are too few for a train / val / test split");

  Splits s;
  s.mode = options.mode;
  s.seed = options.seed;
  for (int i = 0; i < n; ++i) {
    auto& dst = i < n_test ? s.test : i < n_test + n_val ? s.val : s.train;
    const auto& ids = units[keys[i]];
    dst.insert(dst.end(), ids.begin(), ids.end());
  }
  for (auto* v : {&s.train, &s.val, &s.test}) std::sort(v->begin(), v->end());
  return s;
}


Folds MakeFolds(const CornellDataset& ds, SplitMode mode, int k, uint64_t seed) {
  if (k < 2) throw OptionError("--folds must be >= 2, got " + std::to_string(k));
  std::map<int, std::vector<int>> units;
  for (const auto& im : ds.images) {
    if (mode == SplitMode::kObjectWise && im.object_id < 0)
      throw DataError(ds.root + ": object-wise folds need z.txt (image_id object_id category); pcd" +
                      std::to_string(im.id) + " has no object");
    if (im.positives.empty())
      throw DataError(im.pos_path + ": no positive rectangle (image " + std::to_string(im.id) +
                      " cannot be scored)");
    units[UnitOf(im, mode)].push_back(im.id);
  }
  const int n = static_cast<int>(units.size());
  if (k > n)
    throw OptionError("--folds " + std::to_string(k) + " is more than the " + std::to_string(n) + " " +
                      (mode == SplitMode::kImageWise ? "images" : "objects") + " at " + ds.root);
  std::vector<int> keys;
  for (const auto& [key, _] : units) keys.push_back(key);
  Rng rng(seed);
  rng.Shuffle(keys);
  Folds f;
  f.mode = mode;
  f.seed = seed;
  f.images.resize(k);
  for (int i = 0; i < n; ++i) {
    auto& dst = f.images[i % k];
    const auto& ids = units[keys[i]];
    dst.insert(dst.end(), ids.begin(), ids.end());
  }
  for (auto& v : f.images) std::sort(v.begin(), v.end());
  return f;
}

Splits FoldSplits(const CornellDataset& ds, const Folds& folds, int k, double val_fraction) {
  if (k < 0 || k >= folds.size()) throw OptionError("fold " + std::to_string(k) + " out of range");
  if (!(val_fraction >= 0 && val_fraction < 1)) throw OptionError("data.val_fraction must be in [0, 1)");
  Splits s;
  s.mode = folds.mode;
  s.seed = folds.seed;
  s.test = folds.images[k];
  const std::set<int> test(s.test.begin(), s.test.end());
  std::map<int, std::vector<int>> units;  // the other folds' units
  std::set<int> all_units;
  for (const auto& im : ds.images) {
    all_units.insert(UnitOf(im, folds.mode));
    if (!test.count(im.id)) units[UnitOf(im, folds.mode)].push_back(im.id);
  }
  const int n_units = static_cast<int>(all_units.size());
  std::vector<int> keys;
  for (const auto& [key, _] : units) keys.push_back(key);
  Rng rng(Rng::Derive(folds.seed, 1000 + static_cast<uint64_t>(k)));
  rng.Shuffle(keys);
  int n_val = static_cast<int>(std::lround(val_fraction * n_units));
  if (val_fraction > 0 && n_val == 0) n_val = 1;
  if (n_val >= static_cast<int>(keys.size()))
    throw DataError(ds.root + ": fold " + std::to_string(k) + " leaves " + std::to_string(keys.size()) +
                    " units for training and a validation carve-out of " + std::to_string(n_val));
  for (size_t i = 0; i < keys.size(); ++i) {
    auto& dst = static_cast<int>(i) < n_val ? s.val : s.train;
    dst.insert(dst.end(), units[keys[i]].begin(), units[keys[i]].end());
  }
  for (auto* v : {&s.train, &s.val, &s.test}) std::sort(v->begin(), v->end());
  return s;
}

void WriteFolds(const Folds& f, const std::string& path) {
  WriteJsonFile(path, {{"mode", ToString(f.mode)}, {"seed", f.seed}, {"folds", f.images}});
}

Folds ReadFolds(const std::string& path, const CornellDataset& ds) {
  const nlohmann::json j = ReadPartitionFile(path, "folds file");
  Folds f;
  try {
    f.mode = SplitModeFromString(j.at("mode").get<std::string>());
    f.seed = SeedOf(j, path);
    const nlohmann::json& folds = j.at("folds");
    if (!folds.is_array()) throw ParseError(path, 0, "folds must be a list of lists of image ids");
    for (size_t k = 0; k < folds.size(); ++k) f.images.push_back(IdList(folds[k], path, "fold " + std::to_string(k)));
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(path, 0, std::string("not a folds file: ") + e.what());
  } catch (const OptionError& e) {
    throw ParseError(path, 0, e.what());
  }
  if (f.size() < 2) throw ParseError(path, 0, "needs at least 2 folds");
  std::vector<std::string> names;
  for (int k = 0; k < f.size(); ++k) {
    if (f.images[k].empty()) throw DataError(path + ": fold " + std::to_string(k) + " is empty");
    names.push_back("fold " + std::to_string(k));
  }
  std::vector<std::pair<std::string, const std::vector<int>*>> groups;
  for (int k = 0; k < f.size(); ++k) groups.emplace_back(names[k], &f.images[k]);
  CheckPartition(path, ds, f.mode, groups);
  for (auto& fold : f.images) std::sort(fold.begin(), fold.end());
  return f;
}

void WriteSplits(const Splits& s, const std::string& path) {
  WriteJsonFile(path, {{"mode", ToString(s.mode)}, {"seed", s.seed}, {"train", s.train},
                       {"val", s.val}, {"test", s.test}});
}

Splits ReadSplits(const std::string& path, const CornellDataset& ds) {
  const nlohmann::json j = ReadPartitionFile(path, "split file");
  Splits s;
  try {
    s.mode = SplitModeFromString(j.at("mode").get<std::string>());
    s.seed = SeedOf(j, path);
    s.train = IdList(j.at("train"), path, "train");
    s.val = IdList(j.at("val"), path, "val");
    s.test = IdList(j.at("test"), path, "test");
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(path, 0, std::string("not a split file: ") + e.what());
  } catch (const OptionError& e) {
    throw ParseError(path, 0, e.what());
  }
  CheckPartition(path, ds, s.mode, {{"train", &s.train}, {"val", &s.val}, {"test", &s.test}});
  for (auto* v : {&s.train, &s.val, &s.test}) std::sort(v->begin(), v->end());
  return s;
}

}  // namespace graspvs
