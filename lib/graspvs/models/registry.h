// Name -> builder maps, as detectron2's registries: configs select models by name.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "graspvs/common/error.h"

namespace graspvs {

template <typename Model, typename Options>
class Registry {
 public:
  using Builder = std::function<Model(const Options&)>;

  void Add(const std::string& name, Builder b) { builders_[name] = std::move(b); }
  bool Has(const std::string& name) const { return builders_.count(name) > 0; }
  Model Build(const std::string& name, const Options& o) const {
    auto it = builders_.find(name);
    if (it == builders_.end()) {
      std::string known;
      for (const auto& [k, _] : builders_) known += (known.empty() ? "" : ", ") + k;
      throw OptionError("unknown model '" + name + "' (known: " + known + ")");
    }
    return it->second(o);
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> n;
    for (const auto& [k, _] : builders_) n.push_back(k);
    return n;
  }

 private:
  std::map<std::string, Builder> builders_;
};

}  // namespace graspvs
