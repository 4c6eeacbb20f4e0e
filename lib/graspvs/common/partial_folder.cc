#include "graspvs/common/partial_folder.h"

#include <cstdio>
#include <filesystem>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"

namespace fs = std::filesystem;

namespace graspvs {

PartialFolder::PartialFolder(const std::string& out_dir)
    : out_(fs::path(out_dir).lexically_normal().string()),
      tmp_(out_ + ".partial"),
      parts_((fs::path(tmp_) / ".parts").string()) {}

void PartialFolder::RefuseNonEmptyOut() const {
  if (fs::exists(out_) && !fs::is_empty(out_))
    throw Error(out_ + " exists and is not empty: choose another --out or remove it");
}

void PartialFolder::RequireFreeSpace(std::uintmax_t bytes, const std::string& what) const {
  fs::path dir = fs::absolute(out_);
  while (!fs::exists(dir) && dir.has_parent_path() && dir != dir.parent_path()) dir = dir.parent_path();
  std::error_code ec;
  const fs::space_info space = fs::space(dir, ec);
  if (ec) return;  // a filesystem that cannot say: the write itself will tell
  if (space.available >= bytes) return;
  char msg[128];
  std::snprintf(msg, sizeof msg, " needs about %.1f GB, %.1f GB free on ", bytes / 1e9, space.available / 1e9);
  throw Error(out_ + ": " + what + msg + dir.string());
}

void PartialFolder::Begin(std::uintmax_t bytes, const std::string& what) const {
  RefuseNonEmptyOut();
  if (bytes > 0) RequireFreeSpace(bytes, what);
  std::error_code ec;
  fs::remove_all(tmp_, ec);
  fs::create_directories(parts_);
}

void PartialFolder::RequireBegun() const {
  if (!fs::is_directory(parts_)) throw Error(tmp_ + ": not begun (its parts need the folder made first)");
}

void PartialFolder::MarkDone(int i, const nlohmann::json& entry) const {
  WriteJsonFile((fs::path(parts_) / (std::to_string(i) + ".json")).string(), entry);
}

int PartialFolder::CountDone() const {
  std::error_code ec;
  int n = 0;
  for (fs::directory_iterator it(parts_, ec), end; !ec && it != end; it.increment(ec))
    // WriteJsonFile's temporaries are hidden (".name.<pid>-<n>.tmp.json"): not a finished item.
    if (it->path().extension() == ".json" && it->path().filename().string()[0] != '.') ++n;
  return n;
}

std::vector<nlohmann::json> PartialFolder::Collect(int n, const std::string& what) const {
  std::vector<nlohmann::json> entries;
  for (int i = 0; i < n; ++i) {
    const std::string file = (fs::path(parts_) / (std::to_string(i) + ".json")).string();
    if (!fs::exists(file)) throw Error(tmp_ + ": " + what + " " + std::to_string(i) + " was not made by any part");
    entries.push_back(ReadJsonFile(file));
  }
  return entries;
}

void PartialFolder::Commit() const {
  fs::remove_all(parts_);
  const fs::path out(out_);
  if (fs::exists(out)) fs::remove(out);  // an empty folder
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  fs::rename(tmp_, out);
}

void PartialFolder::Abandon() const {
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

}  // namespace graspvs
