// A data-parallel rank's part of every batch of an epoch (train/data_parallel.h): the epoch's
// order is cut into global batches of `batch_size` as one process would, and each global batch is
// split across the ranks in contiguous slices. Every rank gets the same number of entries in a
// batch (ceil(n / world)); a rank whose slice is shorter pads it by repeating an entry of the batch,
// marked as not counted, so that every rank runs every step and the collectives stay in step.
#pragma once

#include <cstdint>
#include <vector>

namespace graspvs {

struct ShardPlan {
  std::vector<int64_t> order;   // the rank's entries, batch after batch, `local_batch` each (the last may be shorter)
  int local_batch = 0;
  std::vector<int> counted;     // per batch: how many of its first entries are the rank's own
  std::vector<int> global;      // per batch: the global batch's size
  int64_t NumBatches() const { return static_cast<int64_t>(global.size()); }
};

// rank in [0, world); batch_size >= world (else a rank would have nothing in every batch).
ShardPlan PlanShard(const std::vector<int64_t>& order, int batch_size, int rank, int world);

}  // namespace graspvs
