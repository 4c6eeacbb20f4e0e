// The middles of a G x G grid of cells over the network input, in codec units ([-1, 1] across
// it): where grasp_fcn's cell offsets start and what the cell loss's cover test measures from.
#pragma once

#include <ATen/core/Tensor.h>

namespace graspvs {

// [G]: cell j's middle on one axis, (j + 0.5) * 2 / G - 1, with `like`'s dtype and device.
at::Tensor CellMiddles(int64_t grid, const at::Tensor& like);

// grasp_fcn's output from its cells' values, channels-last: f is [B, G, G, A, D + 1] (row, column,
// anchor, then a rectangle's D values and its score). Returns [B, G G A D + G G A]: the rectangles
// (x, y made offsets from their cells' middles, in cells) and then the scores, rectangle k =
// cell * A + anchor, cells row-major. The module (GraspNetImpl) and the fast path both use it.
at::Tensor CellsLayout(const at::Tensor& f);

}  // namespace graspvs
