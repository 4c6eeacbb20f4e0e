#include "graspvs/common/yaml_keys.h"

#include <map>

namespace graspvs {

bool FindDuplicateKey(const YAML::Node& map, DuplicateKey* out) {
  if (!map.IsMap()) return false;
  std::map<std::string, YAML::Mark> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) continue;
    const std::string k = kv.first.Scalar();
    if (const auto [it, fresh] = seen.emplace(k, kv.first.Mark()); !fresh) {
      *out = {k, it->second, kv.first.Mark()};
      return true;
    }
  }
  return false;
}

}  // namespace graspvs
