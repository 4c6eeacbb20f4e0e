// YAML maps whose keys must be unique: yaml-cpp keeps the first of a repeated key and says
// nothing, so a file that sets a key twice would silently lose the second value. One check for
// every reader (configs, scene manifests).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace graspvs {

struct DuplicateKey {
  std::string key;
  YAML::Mark first, again;  // where it is given first and where again
};
// The first key of `map` given twice (not recursive); false when every key is unique.
bool FindDuplicateKey(const YAML::Node& map, DuplicateKey* out);

}  // namespace graspvs
