#include "graspvs/config/config.h"

#include "graspvs/common/files.h"
#include "graspvs/common/yaml_keys.h"

#include "graspvs/models/options.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <fstream>
#include <mutex>
#include <sstream>

namespace graspvs {

namespace {

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  return parts;
}

std::string Place(const std::string& file, const YAML::Mark& m) {
  return m.line >= 0 ? file + ":" + std::to_string(m.line + 1) : file;
}

template <typename T>
const char* TypeName();
template <> const char* TypeName<int>() { return "an integer"; }
template <> const char* TypeName<int64_t>() { return "an integer"; }
template <> const char* TypeName<uint64_t>() { return "a non-negative integer"; }
template <> const char* TypeName<double>() { return "a number"; }
template <> const char* TypeName<bool>() { return "true or false"; }
template <> const char* TypeName<std::string>() { return "a string"; }

}  // namespace

Config Config::Defaults() {
  // Parsed once (every config read starts here: a cv or a fuzzer reads thousands), then copied;
  // the lock because yaml-cpp promises nothing about concurrent reads of one tree.
  static const YAML::Node parsed = YAML::Load(DefaultConfigYaml());
  static std::mutex lock;
  Config c;
  std::lock_guard<std::mutex> guard(lock);
  c.root_ = YAML::Clone(parsed);
  return c;
}

Config Config::With(const std::vector<std::string>& overrides) const {
  Config c = *this;
  c.root_ = YAML::Clone(root_);
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + o + ": expected key=value");
    c.Set(o.substr(0, eq), o.substr(eq + 1));
  }
  return c;
}

Config Config::Load(const std::string& path, const std::vector<std::string>& overrides) {
  Config c = Defaults();
  if (!path.empty()) {
    std::ifstream in(path);
    if (!std::filesystem::is_regular_file(path) || !in)
      throw ConfigError(path + ": cannot open config");
    std::stringstream text;
    text << in.rdbuf();
    c = FromYaml(text.str(), path);
  }
  c = c.With(overrides);
  c.ApplyTaskDefaults();
  return c;
}

// Defaults, then a YAML text: the one path for a config file and a checkpoint's stored config.
Config Config::FromYaml(const std::string& yaml, const std::string& origin) {
  Config c = Defaults();
  YAML::Node user;
  try {
    user = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(Place(origin, e.mark) + ": not valid YAML: " + e.msg);
  }
  c.MergeUser(user, origin);
  c.source_ = origin;
  c.ApplyTaskDefaults();
  return c;
}

void Config::MergeUser(const YAML::Node& user, const std::string& origin) {
  if (!user || user.IsNull()) return;
  if (!user.IsMap()) throw ConfigError(origin + ": a config is a map of keys");
  Merge(user, root_, "", origin);
}

void Config::Merge(const YAML::Node& from, YAML::Node into, const std::string& prefix,
                   const std::string& file) {
  if (DuplicateKey d; FindDuplicateKey(from, &d))
    throw ConfigError(Place(file, d.again) + ": '" + (prefix.empty() ? d.key : prefix + "." + d.key) +
                      "' is given twice (also at " + Place(file, d.first) + "): keep one");
  for (const auto& kv : from) {
    if (!kv.first.IsScalar())  // `[a]: 1` or `{a: b}: 1` parse as YAML but name no key
      throw ConfigError(Place(file, kv.first.Mark()) + ": a key must be a plain name, not a list or map");
    const std::string k = kv.first.Scalar();
    const std::string full = prefix.empty() ? k : prefix + "." + k;
    const YAML::Node& const_into = into;  // const lookup: does not insert the key
    const YAML::Node target = const_into[k];
    const std::string where = Place(file, kv.first.Mark());
    if (!target) throw ConfigError(where + ": unknown key '" + full + "'");
    if (target.IsMap()) {
      if (!kv.second.IsMap())
        throw ConfigError(where + ": '" + full + "' is a section: give keys under it");
      Merge(kv.second, into[k], full, file);
    } else if (target.IsSequence()) {  // a list key takes a list of single values
      if (!kv.second.IsSequence())
        throw ConfigError(where + ": '" + full + "' takes a list: [a, b, ...]");
      for (const auto& item : kv.second)
        if (!item.IsScalar())
          throw ConfigError(Place(file, item.Mark()) + ": '" + full + "' items must be single values");
      into[k] = YAML::Clone(kv.second);
      origin_[full] = where;
    } else {
      if (kv.second.IsMap() || kv.second.IsSequence())
        throw ConfigError(where + ": '" + full + "' takes a single value");
      into[k] = YAML::Clone(kv.second);
      origin_[full] = where;
    }
  }
}

namespace {
// yaml-cpp's Node::operator= assigns through to the tree instead of rebinding the handle, so
// walking a path must pass fresh handles down by recursion, never reassign one.
YAML::Node Lookup(const YAML::Node& node, const std::vector<std::string>& parts, size_t i) {
  if (i == parts.size()) return node;
  if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node child = node[parts[i]];  // const lookup: does not insert
  if (!child) return child;
  return Lookup(child, parts, i + 1);
}

void Assign(YAML::Node node, const std::vector<std::string>& parts, size_t i, const YAML::Node& v) {
  if (i + 1 == parts.size()) {
    node[parts[i]] = v;
    return;
  }
  Assign(node[parts[i]], parts, i + 1, v);
}
}  // namespace

// A VS model's own defaults (VsDefaultConfigYaml) replace the grasp CNN's for every key that no
// file or --set gave, so that the resolved config says what the run really uses.
void Config::ApplyTaskDefaults() {
  const YAML::Node name = Find("model.name");
  if (!(name && name.IsScalar() && IsVsModelName(name.Scalar()))) return;
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node, const std::string& prefix) {
    for (const auto& kv : node) {
      const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
      if (kv.second.IsMap()) {
        walk(kv.second, key);
      } else if (!origin_.count(key)) {
        Assign(root_, SplitKey(key), 0, YAML::Clone(kv.second));
      }
    }
  };
  walk(YAML::Load(VsDefaultConfigYaml()), "");
}

void Config::Set(const std::string& key, const std::string& value) {
  const std::string where = "--set " + key + "=" + value;
  const YAML::Node current = Lookup(root_, SplitKey(key), 0);
  if (!current) throw ConfigError(where + ": unknown key '" + key + "'");
  if (current.IsMap()) throw ConfigError(where + ": '" + key + "' is a section");
  YAML::Node v;
  try {
    v = value.empty() ? YAML::Node(std::string()) : YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": not a YAML value: " + e.msg);
  }
  if (current.IsSequence() != v.IsSequence() || v.IsMap())
    throw ConfigError(where + (current.IsSequence() ? ": expected a list [a, b, ...]" : ": expected a single value"));
  if (v.IsSequence())
    for (const auto& item : v)
      if (!item.IsScalar()) throw ConfigError(where + ": '" + key + "' items must be single values");
  Assign(root_, SplitKey(key), 0, v);
  origin_[key] = where;
}

YAML::Node Config::Find(const std::string& key) const { return Lookup(root_, SplitKey(key), 0); }

std::vector<std::string> Config::GetList(const std::string& key) const {
  const YAML::Node n = Find(key);
  if (!n || !n.IsSequence()) throw ConfigError("internal: config key '" + key + "' is not a list in the schema");
  std::vector<std::string> items;
  for (const auto& item : n) items.push_back(item.as<std::string>());
  return items;
}

template <typename T>
T Config::Get(const std::string& key) const {
  const YAML::Node n = Find(key);
  if (!n) throw ConfigError("internal: config key '" + key + "' is not in the schema");
  try {
    if (n.IsNull()) return std::is_same_v<T, std::string> ? T() : n.as<T>();
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw Invalid(key, std::string("must be ") + TypeName<T>() + ", got '" +
                           (n.IsScalar() ? n.Scalar() : std::string("?")) + "'");
  }
}
template int Config::Get<int>(const std::string&) const;
template int64_t Config::Get<int64_t>(const std::string&) const;
template uint64_t Config::Get<uint64_t>(const std::string&) const;
template double Config::Get<double>(const std::string&) const;
template bool Config::Get<bool>(const std::string&) const;
template std::string Config::Get<std::string>(const std::string&) const;

std::string Config::Where(const std::string& key) const {
  auto it = origin_.find(key);
  return it == origin_.end() ? "defaults" : it->second;
}

ConfigError Config::Invalid(const std::string& key, const std::string& what) const {
  return ConfigError(Where(key) + ": " + key + " " + what);
}

void Config::Check(const std::string& why) const {
  if (why.empty()) return;
  // Blame the first key the message names that a file or --set gave (else the first key).
  std::string blamed;
  std::stringstream words(why);
  for (std::string w; words >> w;) {
    while (!w.empty() && !std::isalnum(static_cast<unsigned char>(w.back()))) w.pop_back();
    if (w.find('.') == std::string::npos || !Find(w)) continue;
    if (blamed.empty()) blamed = w;
    if (origin_.count(w)) {
      blamed = w;
      break;
    }
  }
  throw ConfigError((blamed.empty() ? source_ : Where(blamed)) + ": " + why);
}

std::string Config::Dump() const {
  YAML::Emitter out;
  out << root_;
  return std::string(out.c_str()) + "\n";
}

void Config::Write(const std::string& path) const { WriteTextFile(path, Dump()); }

}  // namespace graspvs
