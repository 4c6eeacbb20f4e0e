// The middles of a G x G grid of cells over the network input, in codec units ([-1, 1] across
// it): where grasp_fcn's cell offsets start and what the cell loss's cover test measures from.
#pragma once

#include <ATen/core/Tensor.h>

namespace graspvs {

// [G]: cell j's middle on one axis, (j + 0.5) * 2 / G - 1, with `like`'s dtype and device.
at::Tensor CellMiddles(int64_t grid, const at::Tensor& like);

}  // namespace graspvs
