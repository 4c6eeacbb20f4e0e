// Helpers shared by the tests: the real Cornell sample, temp folders, running the binary.
#pragma once

#include <map>
#include <string>

#include "graspvs/common/error.h"

namespace graspvs::test {

// The message of the E (a graspvs::Error by default) that f() throws, "" when it returns.
template <typename E = Error, typename F>
std::string ErrorMessage(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

// datasets/cornell-sample (set up by scripts/setup.sh). Fails the calling test loudly if absent.
std::string SampleDir();

// A fresh empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  void Write(const std::string& name, const std::string& content) const;
  void Copy(const std::string& from, const std::string& name) const;

 private:
  std::string path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs build/graspvs with the arguments (a shell string) and captures stdout and stderr.
RunResult RunGraspvs(const std::string& args);
// A whole file as a string ("" when it cannot be read).
std::string Slurp(const std::string& path);
// Every regular file under `root`: its path relative to root -> its bytes.
std::map<std::string, std::string> FolderBytes(const std::string& root);
// Runs a shell command line the same way.
RunResult RunCommand(const std::string& command);

}  // namespace graspvs::test
