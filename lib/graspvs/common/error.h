// Typed errors (in the spirit of ViSP's vpException family). Every user-facing failure is one
// of these; apps catch graspvs::Error, print what() once and exit non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace graspvs {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// A file whose content is malformed: the message names the file and, when known, the line.
class ParseError : public Error {
 public:
  ParseError(const std::string& file, int line, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

// A dataset that is well-formed file by file but unusable as a whole (missing images, no labels...).
class DataError : public Error {
 public:
  using Error::Error;
};

// An option or config value out of range; the message names the key.
class OptionError : public Error {
 public:
  using Error::Error;
};

}  // namespace graspvs
