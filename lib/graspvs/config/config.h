// Configs: one schema with every default in one place (defaults.cc, as detectron2's
// defaults.py), YAML files that set only what differs, `--set key=value` overrides, and errors
// that name the file, line and key. No LibTorch here.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <vector>

#include "graspvs/common/error.h"

namespace graspvs {

class ConfigError : public OptionError {
 public:
  using OptionError::OptionError;
};

class Config {
 public:
  // The defaults alone.
  static Config Defaults();
  // Defaults, then the file (if not empty), then each `key=value` override, in order. A key
  // absent from the defaults, a map where a value belongs (or the reverse) is a ConfigError.
  static Config Load(const std::string& path, const std::vector<std::string>& overrides = {});
  // Defaults, then a YAML text (a resolved config stored in a checkpoint); `origin` names it
  // in errors.
  static Config FromYaml(const std::string& yaml, const std::string& origin);

  // A deep copy with `key=value` overrides applied, as --set applies them (Config copies share
  // their YAML tree; this one does not).
  Config With(const std::vector<std::string>& overrides) const;

  // Typed read of a dotted key ("train.batch_size"); a value of the wrong type is a ConfigError
  // naming where it was set.
  template <typename T>
  T Get(const std::string& key) const;
  // A list key ("scenes.textures"), as strings.
  std::vector<std::string> GetList(const std::string& key) const;
  // A ConfigError for `key`: "FILE:LINE: key: what" (or "--set key=...: what", or "defaults").
  ConfigError Invalid(const std::string& key, const std::string& what) const;
  // Throws Invalid(key, rest) for a Validate() message "key rest" (the dotted key first, as
  // every Options::Validate in graspvs words it); does nothing for "".
  void Check(const std::string& why) const;
  // Where the value of `key` came from.
  std::string Where(const std::string& key) const;

  // The resolved config, every key (for the run folder).
  std::string Dump() const;
  void Write(const std::string& path) const;  // atomic
  const std::string& source() const { return source_; }

 private:
  YAML::Node Find(const std::string& key) const;
  void MergeUser(const YAML::Node& user, const std::string& origin);
  void Merge(const YAML::Node& from, YAML::Node into, const std::string& prefix,
             const std::string& origin_file);
  void Set(const std::string& key, const std::string& value);
  void ApplyTaskDefaults();

  YAML::Node root_;
  std::string source_;                          // the file given to Load, or ""
  std::map<std::string, std::string> origin_;  // key -> "file:line" or "--set ..."
};

// The defaults tree as YAML text: the one place where every key and default lives.
const char* DefaultConfigYaml();
// What a VS model (model.name vs1..vs4) uses instead, for the keys a config does not set.
const char* VsDefaultConfigYaml();

}  // namespace graspvs
