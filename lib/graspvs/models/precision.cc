#include "graspvs/models/precision.h"

#include <ATen/autocast_mode.h>

namespace graspvs {

PrecisionGuard::PrecisionGuard(Precision p) : active_(p == Precision::kBFloat16) {
  if (!active_) return;
  was_enabled_ = at::autocast::is_cpu_enabled();
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::set_cpu_enabled(true);
  at::autocast::increment_nesting();
}

PrecisionGuard::~PrecisionGuard() {
  if (!active_) return;
  // The outermost guard drops autocast's cache of bfloat16 weight copies: the optimiser changes
  // the weights before the next forward.
  if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  at::autocast::set_cpu_enabled(was_enabled_);
}

}  // namespace graspvs
