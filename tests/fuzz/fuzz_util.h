// Shared by the fuzz targets: the input as a file (the parsers read paths), in memory-backed
// /dev/shm when it exists. graspvs' typed errors are the expected answer to bad input; any other
// exception escapes and libFuzzer reports it as a crash.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace graspvs::fuzz {

inline std::string InputFile(const uint8_t* data, size_t size, const char* name) {
  static const std::string dir = [] {
    const std::string d = (std::filesystem::exists("/dev/shm") ? std::string("/dev/shm") : std::string("/tmp")) +
                          "/graspvs-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = dir + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace graspvs::fuzz
