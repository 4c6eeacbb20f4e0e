// Data-parallel training on LibTorch's c10d: the ranks of one world (train/launch.h's WorldEnv)
// meet at rank 0's TCPStore, refuse to start unless they train the same config, and then sum
// over a Gloo process group what one process would compute on the whole batch: each parameter's
// gradient and the loss once per step (one collective), and batch norm's statistics in the forward
// (models/batch_scope.h). Every rank holds the same weights throughout: the same start (seeded),
// the same summed gradients, the same optimiser.
#pragma once

#include <torch/nn/module.h>

#include <memory>
#include <string>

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
  void Barrier();
  // Seconds spent in collectives since the last call (a step's: waiting for the slowest rank included).
  double TakeSyncSeconds();

  struct Impl;  // the store and the group (data_parallel.cc)

 private:
  std::unique_ptr<Impl> impl_;
  int rank_ = 0;
  int world_size_ = 1;
};

}  // namespace graspvs
