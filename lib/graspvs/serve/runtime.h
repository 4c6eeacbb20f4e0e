// Process-wide runtime settings, set once at start-up (LibTorch allows the inter-op thread
// count to be set only once, before any parallel work). Torch-free header.
#pragma once

#include <string>

namespace graspvs {

// LibTorch intra-op threads = n, inter-op threads = 1, denormals flushed to zero, OpenCV
// single-threaded (its work runs on graspvs' own loader threads, beside LibTorch's).
void InitThreads(int n);
int TorchThreads();
// OpenMP's thread count is per thread: one that LibTorch did not start (an HTTP connection's, a
// stream's reader) begins with the library default, every core, and the kernels it calls start
// OpenMP teams of that size beside the other threads' (measured: serve under 4 clients answered
// 14 % fewer requests/s). The predictors call this before a network runs, so every thread uses
// InitThreads' n. Cheap after the first call in a thread.
void UseTorchThreadsHere();

// glibc's allocator: keep freed memory for reuse instead of handing it back to the kernel.
// By default every block above a (dynamic, at most 32 MB) threshold is mmap'ed and unmapped on
// free, so each training step's activations are page-faulted and zero-filled afresh: measured
// here, 80 VS training steps took 56 s (42 s of it in the kernel) against 16 s with this. Call
// first thing in main; a MALLOC_MMAP_THRESHOLD_ / MALLOC_TRIM_THRESHOLD_ in the environment
// wins. Costs resident memory up to the peak, which the process would touch again anyway.
void KeepFreedMemory();
std::string CpuName();  // /proc/cpuinfo "model name"

}  // namespace graspvs
