#include "graspvs/common/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "graspvs/common/error.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {
// fsync of a file or folder; false when it could not be opened or flushed.
bool Sync(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

std::string TempPathFor(const std::string& path) {
  static std::atomic<uint64_t> counter{0};
  const fs::path p(path);
  const std::string name = "." + p.stem().string() + "." + std::to_string(::getpid()) + "-" +
                           std::to_string(counter++) + ".tmp" + p.extension().string();
  return (p.parent_path() / name).string();
}

void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = TempPathFor(path);
  std::error_code ec;
  try {
    write(tmp);
    if (!Sync(tmp, false)) throw Error("cannot write " + path + ": the temporary file did not reach the disk");
    fs::rename(tmp, path, ec);
    if (ec) throw Error("cannot write " + path + ": " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  const fs::path dir = fs::path(path).parent_path();
  Sync(dir.empty() ? "." : dir.string(), true);  // the rename itself; best effort
}

void WriteTextFile(const std::string& path, const std::string& text) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << text;
    out.close();
    if (!out) throw Error("cannot write " + path);
  });
}

void WriteJsonFile(const std::string& path, const nlohmann::json& j) { WriteTextFile(path, j.dump(1) + "\n"); }

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!fs::is_regular_file(path) || !in) throw Error("cannot read " + path);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw ParseError(path, 0, "not JSON");
  return j;
}

}  // namespace graspvs
