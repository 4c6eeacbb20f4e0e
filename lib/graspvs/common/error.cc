#include "graspvs/common/error.h"

namespace graspvs {

namespace {
std::string Where(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}
}  // namespace

ParseError::ParseError(const std::string& file, int line, const std::string& what)
    : Error(Where(file, line) + ": " + what), file_(file), line_(line) {}

}  // namespace graspvs
