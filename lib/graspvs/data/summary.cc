#include "graspvs/data/summary.h"

#include <algorithm>
#include <numeric>
#include <set>

#include "graspvs/common/error.h"

namespace graspvs {

std::vector<int> ImageIndices(const CornellDataset& ds, const std::vector<int>& ids) {
  std::vector<int> out;
  for (int id : ids) {
    const int i = ds.IndexOf(id);
    if (i < 0) throw DataError("image " + std::to_string(id) + " is not in " + ds.root);
    out.push_back(i);
  }
  return out;
}

namespace {
nlohmann::json Stats(std::vector<int> v) {
  if (v.empty()) return {{"min", 0}, {"median", 0}, {"mean", 0}, {"max", 0}, {"zero", 0}};
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
  return {{"min", v.front()},
          {"median", median},
          {"mean", std::accumulate(v.begin(), v.end(), 0.0) / n},
          {"max", v.back()},
          {"zero", std::count(v.begin(), v.end(), 0)}};
}
}  // namespace

nlohmann::json DatasetSummary(const CornellDataset& ds, const CropOptions& crops,
                              const std::vector<Splits>& splits) {
  std::vector<int> all(ds.images.size());
  std::iota(all.begin(), all.end(), 0);
  const std::vector<int> counts = CountCrops(ds, all, crops);
  const long total = std::accumulate(counts.begin(), counts.end(), 0L);

  nlohmann::json by_image = nlohmann::json::object();
  for (size_t i = 0; i < all.size(); ++i) by_image[std::to_string(ds.images[i].id)] = counts[i];

  nlohmann::json j = {
      {"root", ds.root},
      {"images", ds.images.size()},
      {"rectangles", {{"positive", ds.NumPositives()}, {"negative", ds.NumNegatives()}}},
      {"nan_rectangles_skipped", ds.NumNanSkipped()},
      {"objects", ds.NumObjects()},
      {"object_map", ds.object_map_path},
      {"crop",
       {{"window", crops.window}, {"out_size", crops.out_size}, {"stride", crops.stride},
        {"seed", crops.seed}}},
      {"instances",
       {{"total", total},
        {"per_image", Stats(counts)},
        {"full_cgd_estimate",
         static_cast<long>(static_cast<double>(total) / ds.images.size() * kFullCgdImages + 0.5)},
        {"by_image", by_image}}},
  };
  nlohmann::json sj = nlohmann::json::object();
  for (const Splits& s : splits) {
    nlohmann::json m = {{"seed", s.seed}};
    for (const std::string name : {"train", "val", "test"}) {
      const std::vector<int> idx = ImageIndices(ds, s.Get(name));
      std::set<int> objects;
      for (int i : idx)
        if (ds.images[i].object_id >= 0) objects.insert(ds.images[i].object_id);
      long inst = 0;
      for (int c : CountCrops(ds, idx, crops)) inst += c;
      m[name] = {{"images", idx.size()}, {"objects", objects.size()}, {"instances", inst}};
    }
    sj[ToString(s.mode)] = m;
  }
  j["splits"] = sj;
  return j;
}

}  // namespace graspvs
