// Files that readers never see half-written: written under a unique temporary name beside the
// target, flushed to disk, renamed into place, the folder flushed too. One place for every
// result file graspvs writes (JSON, configs, images, checkpoints).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace graspvs {

// A fresh hidden name beside `path` that keeps its extension (so writers that pick a format by
// extension still can): dir/.name.<pid>-<n>.tmp.ext.
std::string TempPathFor(const std::string& path);

// Calls write(tmp) with a TempPathFor(path), then makes tmp durable and renames it to path. On
// any failure the temporary file is removed and an Error naming `path` is thrown.
void WriteAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

void WriteTextFile(const std::string& path, const std::string& text);  // atomic
void WriteJsonFile(const std::string& path, const nlohmann::json& j);  // atomic, indented
// A JSON file; Error when it cannot be read, ParseError when it is not JSON.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace graspvs
