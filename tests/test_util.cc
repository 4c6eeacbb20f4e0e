#include "test_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace graspvs::test {

std::string SampleDir() {
  const std::string dir = GRASPVS_SAMPLE_DIR;
  if (!fs::exists(fs::path(dir) / "pcd0100r.png"))
    ADD_FAILURE() << dir << " is missing: run scripts/setup.sh (it links ../shared/data/cornell)";
  return dir;
}

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "graspvs_test_XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}
TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}
void TempDir::Write(const std::string& name, const std::string& content) const {
  fs::create_directories(fs::path(*this / name).parent_path());
  std::ofstream(*this / name, std::ios::binary) << content;
}
void TempDir::Copy(const std::string& from, const std::string& name) const {
  fs::create_directories(fs::path(*this / name).parent_path());
  fs::copy_file(from, *this / name, fs::copy_options::overwrite_existing);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> FolderBytes(const std::string& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), root).string()] = Slurp(e.path().string());
  return out;
}

RunResult RunGraspvs(const std::string& args) { return RunCommand(std::string(GRASPVS_BINARY) + " " + args); }

RunResult RunCommand(const std::string& command) {
  TempDir tmp;
  const std::string cmd = command + " >" + (tmp / "out") + " 2>" + (tmp / "err") + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(tmp / "out");
  r.err = Slurp(tmp / "err");
  return r;
}

}  // namespace graspvs::test
