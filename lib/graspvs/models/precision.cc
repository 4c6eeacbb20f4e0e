#include "graspvs/models/precision.h"

#include <ATen/autocast_mode.h>

namespace graspvs {

PrecisionGuard::PrecisionGuard(Precision p, bool cuda) : active_(p == Precision::kBFloat16), cuda_(cuda) {
  if (!active_) return;
  if (cuda_) {
    was_enabled_ = at::autocast::is_enabled();
    at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
    at::autocast::set_enabled(true);
  } else {
    was_enabled_ = at::autocast::is_cpu_enabled();
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    at::autocast::set_cpu_enabled(true);
  }
  at::autocast::increment_nesting();
}

PrecisionGuard::~PrecisionGuard() {
  if (!active_) return;
  // The outermost guard drops autocast's cache of bfloat16 weight copies: the optimiser changes
  // the weights before the next forward.
  if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  if (cuda_)
    at::autocast::set_enabled(was_enabled_);
  else
    at::autocast::set_cpu_enabled(was_enabled_);
}

}  // namespace graspvs
