// Options of the fast inference paths (grasp_engine.h, vs_engine.h), and what they report about
// the path they took. Torch-free.
#pragma once

#include <string>
#include <vector>

namespace graspvs {

struct EngineOptions {
  enum class Winograd { kAuto, kOn, kOff };
  bool onednn = true;                   // oneDNN primitives (serve/onednn.h), when built with oneDNN
  // kAuto: Winograd at 1 thread, direct at more (a rule, so results do not depend on a timing race)
  Winograd winograd = Winograd::kAuto;
};

// How one convolution chain of a fast path runs, for one input shape.
enum class ConvPath {
  kOneDnn,             // oneDNN primitives made once for the shape (the fast path proper)
  kLibTorchPrepacked,  // fallback: LibTorch's prepacked mkldnn convolutions, same results, slower
  kLibTorchConv2d,     // fallback where LibTorch has no prepacked ops: at::conv2d
};

inline const char* ToString(ConvPath p) {
  switch (p) {
    case ConvPath::kOneDnn:
      return "oneDNN";
    case ConvPath::kLibTorchPrepacked:
      return "LibTorch prepacked";
    case ConvPath::kLibTorchConv2d:
      return "LibTorch conv2d";
  }
  return "?";
}

// What a compiled fast path runs for one input shape (DescribeGraspEngine, DescribeVsEngine).
struct EngineDescription {
  std::string text;             // for logs, e.g. "oneDNN 2.6.3: conv1 brgconv:avx512_core + pool ..."
  std::vector<ConvPath> paths;  // one per convolution chain (the grasp CNN has one, VS models 2-3)
};

}  // namespace graspvs
