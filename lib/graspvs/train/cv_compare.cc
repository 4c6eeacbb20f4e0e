#include "graspvs/train/cv_compare.h"

#include <filesystem>
#include <map>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/common/stats.h"
#include "graspvs/train/cv_layout.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {

struct CvImages {
  std::map<int, nlohmann::json> by_id;  // each scored image's per_image entry
};

CvImages ReadCvImages(const std::string& dir) {
  const std::string cv_path = dir + "/cv.json";
  if (!fs::exists(cv_path)) throw Error(dir + ": not a finished cv folder (no cv.json; `graspvs cv --resume` finishes one)");
  const nlohmann::json cv = ReadJsonFile(cv_path);
  if (!cv.contains("folds") || !cv["folds"].is_number_integer())
    throw Error(cv_path + ": no integer \"folds\"");
  CvImages r;
  for (int k = 0; k < cv["folds"].get<int>(); ++k) {
    const std::string path = CvFoldScorePath(dir, k);
    if (!fs::exists(path)) throw Error(path + ": missing (the cv's fold " + std::to_string(k) + " is not scored)");
    const nlohmann::json score = ReadJsonFile(path);
    if (!score.contains("per_image") || !score["per_image"].is_array())
      throw Error(path + ": no \"per_image\" array");
    for (const nlohmann::json& im : score["per_image"]) {
      if (!im.contains("id") || !im["id"].is_number_integer() || !im.contains("success") || !im["success"].is_boolean())
        throw Error(path + ": a per_image entry without an integer \"id\" and a boolean \"success\"");
      const int id = im["id"].get<int>();
      if (!r.by_id.emplace(id, im).second)
        throw Error(path + ": image " + std::to_string(id) + " is scored twice in the cv");
    }
  }
  return r;
}

}  // namespace

nlohmann::json CompareCrossValidations(const std::string& a_dir, const std::string& b_dir) {
  const CvImages a = ReadCvImages(a_dir), b = ReadCvImages(b_dir);
  for (const auto& [id, im] : a.by_id)
    if (!b.by_id.count(id))
      throw Error(b_dir + ": image " + std::to_string(id) + " of " + a_dir + " is not scored here (not the same images)");
  if (b.by_id.size() != a.by_id.size())
    throw Error(a_dir + " scored " + std::to_string(a.by_id.size()) + " images, " + b_dir + " " +
                std::to_string(b.by_id.size()) + ": not the same images");
  int both = 0, only_a = 0, only_b = 0, neither = 0;
  nlohmann::json discordant = nlohmann::json::array();
  for (const auto& [id, im] : a.by_id) {
    const bool sa = im["success"].get<bool>(), sb = b.by_id.at(id)["success"].get<bool>();
    both += sa && sb;
    neither += !sa && !sb;
    only_a += sa && !sb;
    only_b += !sa && sb;
    if (sa != sb)
      discordant.push_back({{"id", id}, {"object", im.value("object", -1)}, {"category", im.value("category", "")},
                            {"a", sa}, {"b", sb}});
  }
  const auto folds = [](const std::string& dir) {
    const std::string p = dir + "/folds.json";
    return fs::exists(p) ? ReadJsonFile(p) : nlohmann::json();
  };
  const nlohmann::json fa = folds(a_dir);
  const int n = static_cast<int>(a.by_id.size());
  return {{"a", {{"dir", a_dir}, {"correct", both + only_a}, {"images", n}}},
          {"b", {{"dir", b_dir}, {"correct", both + only_b}, {"images", n}}},
          {"images", n},
          {"both", both},
          {"only_a", only_a},
          {"only_b", only_b},
          {"neither", neither},
          {"p_exact", McNemarExactP(only_a, only_b)},
          {"same_folds", !fa.is_null() && fa == folds(b_dir)},
          {"discordant", discordant}};
}

}  // namespace graspvs
