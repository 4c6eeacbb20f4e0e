// Data-parallel training on LibTorch's c10d: the ranks of one world (train/launch.h's WorldEnv)
// meet at rank 0's TCPStore, refuse to start unless they train the same config, and then sum
// over a Gloo process group what one process would compute on the whole batch: each parameter's
// gradient and the loss once per step (one collective), and batch norm's statistics in the forward
// (models/batch_scope.h). Every rank holds the same weights throughout: the same start (seeded),
// the same summed gradients, the same optimiser.
#pragma once

#include <torch/nn/module.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "graspvs/data/shard.h"
#include "graspvs/models/batch_scope.h"
#include "graspvs/models/precision.h"
#include "graspvs/train/launch.h"

namespace graspvs {

class DataParallel {
 public:
  // Blocks until the world has met (at most `timeout_seconds`, which also bounds every collective:
  // a rank that stops answering fails the others within it; one that dies, at once). `fingerprint`
  // (the resolved config) must be the same on every rank: an Error on every rank otherwise.
  DataParallel(const WorldEnv& env, const std::string& fingerprint, double timeout_seconds);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return rank_; }
  int world_size() const { return world_size_; }
  // Sums every parameter's gradient over the ranks (a missing one counts as zeros) and `loss`
  // with them; returns the summed loss. Each rank's loss is its share of the global batch's.
  double AllReduceGradients(torch::nn::Module& model, double loss);
  // Sums `t` (dense, CPU) in place over the ranks: batch norm's statistics (models/batch_scope.h).
  void AllReduceInPlace(torch::Tensor& t);
  // Seconds spent in collectives since the last call (a step's: waiting for the slowest rank included).
  double TakeSyncSeconds();

  struct Impl;  // the store and the group (data_parallel.cc)

 private:
  std::unique_ptr<Impl> impl_;
  int rank_ = 0;
  int world_size_ = 1;
};

// Whether this process writes the run folder: alone, or rank 0 of a world.
inline bool WritesRunFolder(const DataParallel* dp) { return !dp || dp->rank() == 0; }

// What a training task does for its rank, the same for every network: its share of each epoch's
// global batches (data/shard.h), the forward under the batch scope (batch norm over the ranks,
// dropout keyed by (seed, epoch, sample)) in train.precision, and its share of the global batch's
// loss. Alone (dp null) the share is the whole batch and the loss is the task's own.
class RankShare {
 public:
  RankShare(DataParallel* dp, int batch_size, uint64_t seed, Precision precision = Precision::kFloat32,
            const torch::Device& device = torch::kCPU);
  // Where the task's model lives (train.device): its batches go there, its outputs come back.
  const torch::Device& device() const { return device_; }
  // The epoch's order as one process would use it (a function of seed and epoch).
  void BeginEpoch(const std::vector<int64_t>& order, int epoch);
  const ShardPlan& plan() const { return plan_; }
  // forward() on batch `b`, whose entries are `samples` (ids in the order: their dropout keys);
  // the result in float32 whatever the precision, so that the loss is float32.
  torch::Tensor Forward(int64_t b, const std::vector<int64_t>& samples, const std::function<torch::Tensor()>& forward);
  // loss_of(counted) is the mean loss of the first `counted` entries of batch `b`: returned as
  // this rank's share of the global batch's mean (a rank with no entry: 0, yet a graph that
  // runs every collective of the backward pass). `pred` is Forward's result.
  torch::Tensor Loss(int64_t b, const torch::Tensor& pred, const std::function<torch::Tensor(int64_t)>& loss_of) const;

 private:
  DataParallel* dp_;
  int batch_size_;
  uint64_t seed_;
  Precision precision_;
  torch::Device device_;
  AllReduceSum all_reduce_;  // dp_'s sum, for batch norm (alive through the backward pass)
  ShardPlan plan_;
  uint64_t dropout_seed_ = 0;
};

}  // namespace graspvs
