#include "graspvs/data/shard.h"

#include <algorithm>

#include "graspvs/common/error.h"

namespace graspvs {

ShardPlan PlanShard(const std::vector<int64_t>& order, int batch_size, int rank, int world) {
  if (world < 1 || rank < 0 || rank >= world)
    throw Error("data-parallel: rank " + std::to_string(rank) + " is not in [0, " + std::to_string(world) + ")");
  if (batch_size < world)
    throw OptionError("train.batch_size " + std::to_string(batch_size) + " is smaller than the " +
                      std::to_string(world) + " data-parallel processes: each must get a sample of every batch");
  ShardPlan p;
  p.local_batch = (batch_size + world - 1) / world;
  const int64_t total = static_cast<int64_t>(order.size());
  for (int64_t begin = 0; begin < total; begin += batch_size) {
    const int n = static_cast<int>(std::min<int64_t>(batch_size, total - begin));
    // Slices as even as integers allow: rank r holds [r n / world, (r + 1) n / world).
    const int64_t lo = begin + static_cast<int64_t>(rank) * n / world;
    const int64_t hi = begin + static_cast<int64_t>(rank + 1) * n / world;
    const int width = (n + world - 1) / world;
    for (int64_t i = lo; i < hi; ++i) p.order.push_back(order[i]);
    const int64_t pad = lo < hi ? order[lo] : order[begin];
    for (int64_t i = hi - lo; i < width; ++i) p.order.push_back(pad);
    p.counted.push_back(static_cast<int>(hi - lo));
    p.global.push_back(n);
  }
  return p;
}

}  // namespace graspvs
