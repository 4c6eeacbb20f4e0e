// The number format of a training forward pass (train.precision). float32 is LibTorch's default;
// bfloat16 runs the convolutions and matrix products in bfloat16 through LibTorch's CPU autocast
// (oneDNN's AVX-512 BF16 kernels where the CPU has them) while the weights, the optimiser, batch
// norm's statistics and the loss stay float32. Evaluation and inference always run float32.
#pragma once

#include <string>

namespace graspvs {

enum class Precision { kFloat32, kBFloat16 };

// Whether this CPU computes bfloat16 natively (AVX-512 BF16); elsewhere bfloat16 is emulated and
// several times slower than float32.
inline bool CpuHasBf16() { return __builtin_cpu_supports("avx512bf16"); }

// "float32" | "bfloat16" | "auto" (bfloat16 where the CPU computes it natively, else float32, so a
// recipe tuned in bfloat16 does not train for hours on a CPU without it); false for anything else.
inline bool ParsePrecision(const std::string& name, Precision* out, bool has_bf16 = CpuHasBf16()) {
  if (name != "float32" && name != "bfloat16" && name != "auto") return false;
  *out = name == "bfloat16" || (name == "auto" && has_bf16) ? Precision::kBFloat16 : Precision::kFloat32;
  return true;
}
inline const char* ToString(Precision p) { return p == Precision::kBFloat16 ? "bfloat16" : "float32"; }

// The guard below lives in the LibTorch part of the library (precision.cc).

// Autocast on the calling thread for as long as the guard lives (kFloat32: nothing): the CPU's,
// or with `cuda` the GPU's (train.device cuda; not run here: no GPU).
class PrecisionGuard {
 public:
  explicit PrecisionGuard(Precision p, bool cuda = false);
  ~PrecisionGuard();
  PrecisionGuard(const PrecisionGuard&) = delete;
  PrecisionGuard& operator=(const PrecisionGuard&) = delete;

 private:
  bool active_ = false;
  bool cuda_ = false;
  bool was_enabled_ = false;
};

}  // namespace graspvs
