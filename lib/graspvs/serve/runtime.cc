#include "graspvs/serve/runtime.h"

#include <ATen/Context.h>
#include <ATen/Parallel.h>

#include <malloc.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/core.hpp>

namespace graspvs {

void InitThreads(int n) {
  static bool done = false;
  if (done) return;
  done = true;
  at::set_num_interop_threads(1);
  // Denormal floats (tiny activations of a trained net) run ~100x slower on x86: flush them.
  at::globalContext().setFlushDenormal(true);
  at::set_num_threads(n);
  cv::setNumThreads(1);
}

void KeepFreedMemory() {
  constexpr int kGiB = 1 << 30;
  if (!std::getenv("MALLOC_MMAP_THRESHOLD_")) mallopt(M_MMAP_THRESHOLD, kGiB);
  if (!std::getenv("MALLOC_TRIM_THRESHOLD_")) mallopt(M_TRIM_THRESHOLD, kGiB);
}

int TorchThreads() { return at::get_num_threads(); }

void UseTorchThreadsHere() { at::internal::lazy_init_num_threads(); }

std::string CpuName() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const size_t c = line.find(':');
      return c == std::string::npos ? line : line.substr(c + 2);
    }
  return "unknown";
}

}  // namespace graspvs
