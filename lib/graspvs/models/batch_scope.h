// What a training forward needs beyond its inputs when one batch is split across data-parallel
// ranks (train/data_parallel.h): batch norm takes its statistics over every rank's samples (as
// PyTorch's SyncBatchNorm), and dropout keys each sample's mask by the sample itself, not by the
// rank's random stream, so that N processes compute what one process computes on the whole batch.
// Outside a scope (inference, evaluation, tests) the layers are LibTorch's own.
#pragma once

#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/dropout.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace graspvs {

// Sums a tensor in place over the ranks (every rank calls it in the same order).
using AllReduceSum = std::function<void(torch::Tensor&)>;

struct BatchScope {
  // The ranks' sum; must outlive the backward pass (batch norm's backward sums too). Null: this
  // process holds the whole batch.
  const AllReduceSum* all_reduce_sum = nullptr;
  // The first `counted` samples are the rank's share; the rest only pad it so that every rank runs
  // every step (they enter no statistic and no loss). -1: all count.
  int64_t counted = -1;
  // One key per sample: its dropout masks are drawn from Rng(Derive(key, k)) for the k-th dropout
  // of the forward. Empty: LibTorch's dropout on its global generator.
  std::vector<uint64_t> dropout_keys;
  int dropout_calls = 0;  // the forward's dropouts so far (set by Dropout)
};

// Makes `scope` the calling thread's for as long as the guard lives.
class BatchScopeGuard {
 public:
  explicit BatchScopeGuard(BatchScope* scope);
  ~BatchScopeGuard();
  BatchScopeGuard(const BatchScopeGuard&) = delete;
  BatchScopeGuard& operator=(const BatchScopeGuard&) = delete;

 private:
  BatchScope* previous_;
};

// bn(x), in training mode under a scope with all_reduce_sum: the batch's statistics over every
// rank's counted samples (one sum in the forward pass, one in the backward), the running
// statistics updated as LibTorch's with them. LibTorch's fused kernels do the elementwise work,
// so it needs no more memory than LibTorch's own layer.
torch::Tensor BatchNorm(torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x);
// drop(x), in training mode under a scope with dropout keys: each sample's mask from its key.
torch::Tensor Dropout(torch::nn::DropoutImpl& drop, const torch::Tensor& x);

}  // namespace graspvs
