// Process-wide runtime settings, set once at start-up (LibTorch allows the inter-op thread
// count to be set only once, before any parallel work). Torch-free header.
#pragma once

#include <string>

namespace graspvs {

// LibTorch intra-op threads = n, inter-op threads = 1, denormals flushed to zero, OpenCV
// single-threaded (its work runs on graspvs' own loader threads, beside LibTorch's).
void InitThreads(int n);
int TorchThreads();
std::string CpuName();  // /proc/cpuinfo "model name"

}  // namespace graspvs
