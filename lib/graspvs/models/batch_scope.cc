#include "graspvs/models/batch_scope.h"

#include <torch/torch.h>

#include "graspvs/common/rng.h"

namespace graspvs {

namespace {
thread_local BatchScope* current_scope = nullptr;
}  // namespace

BatchScopeGuard::BatchScopeGuard(BatchScope* scope) : previous_(current_scope) {
  current_scope = scope;
  if (scope) scope->dropout_calls = 0;
}

BatchScopeGuard::~BatchScopeGuard() { current_scope = previous_; }

namespace {

// Batch norm whose statistics are sums over the ranks (PyTorch's SyncBatchNorm, on the CPU).
// Forward: each rank's per-channel count, mean and variance, combined in double
// over the ranks (Chan's formula); then LibTorch's fused normalisation with those statistics.
// Backward: dx = w invstd (dy - sum(dy) / n - xhat sum(dy xhat) / n) with both sums over the ranks;
// dw and db stay this rank's (the trainer sums every gradient after the backward pass).
struct SyncBatchNormFunction : torch::autograd::Function<SyncBatchNormFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, torch::Tensor x, torch::Tensor weight,
                               torch::Tensor bias, int64_t counted, int64_t reduce_ptr, int64_t bn_ptr) {
    const auto& all_reduce = *reinterpret_cast<const AllReduceSum*>(reduce_ptr);
    auto& bn = *reinterpret_cast<torch::nn::BatchNorm2dImpl*>(bn_ptr);
    const int64_t c = x.size(1);
    const double per_sample = static_cast<double>(x.size(2) * x.size(3));
    // [count, C sums, C sums of squares about 0] in double: the subtraction below keeps its digits.
    torch::Tensor stats = torch::zeros({1 + 2 * c}, torch::kFloat64);
    if (counted > 0) {
      // LibTorch's batch-norm statistics kernel (vectorised; var_mean's Welford loop is scalar and
      // strided on channels-last input, a third of a step's time).
      const auto [mean, var] = at::batch_norm_update_stats(x.narrow(0, 0, counted), {}, {}, 0.0);
      const double n_r = static_cast<double>(counted) * per_sample;
      const torch::Tensor m = mean.to(torch::kFloat64);
      stats[0] = n_r;
      stats.narrow(0, 1, c).copy_(m * n_r);
      stats.narrow(0, 1 + c, c).copy_((var.to(torch::kFloat64) + m * m) * n_r);
    }
    all_reduce(stats);
    const double n = stats[0].item<double>();
    TORCH_CHECK(n > 0, "SyncBatchNorm: no counted sample on any rank");
    const torch::Tensor mean64 = stats.narrow(0, 1, c) / n;
    const torch::Tensor var64 = (stats.narrow(0, 1 + c, c) / n - mean64 * mean64).clamp_min(0);
    const torch::Tensor mean = mean64.to(torch::kFloat), var = var64.to(torch::kFloat);
    const double eps = bn.options.eps();
    {
      const double m = bn.options.momentum().value_or(0.1);
      bn.running_mean.mul_(1 - m).add_(mean, m);
      bn.running_var.mul_(1 - m).add_(var * (n / std::max(n - 1, 1.0)), m);
      bn.num_batches_tracked.add_(1);
    }
    const torch::Tensor invstd = torch::rsqrt(var + eps);
    ctx->save_for_backward({x, weight, mean, invstd});
    ctx->saved_data["counted"] = counted;
    ctx->saved_data["reduce"] = reduce_ptr;
    ctx->saved_data["n"] = n;
    ctx->saved_data["eps"] = eps;
    return at::batch_norm(x, weight, bias, mean, var, /*training=*/false, 0.0, eps, /*cudnn_enabled=*/false);
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &weight = saved[1], &mean = saved[2], &invstd = saved[3];
    const int64_t counted = ctx->saved_data["counted"].toInt();
    const auto& all_reduce = *reinterpret_cast<const AllReduceSum*>(ctx->saved_data["reduce"].toInt());
    const double n = ctx->saved_data["n"].toDouble();
    const int64_t c = x.size(1);
    const torch::Tensor dy = grads[0].contiguous(x.suggest_memory_format());
    // This rank's sum(dy xhat) and sum(dy) per channel, by LibTorch's fused backward.
    torch::Tensor dw = torch::zeros({c}), db = torch::zeros({c});
    if (counted > 0) {
      auto r = at::native_batch_norm_backward(dy.narrow(0, 0, counted), x.narrow(0, 0, counted), weight, {}, {}, mean,
                                              invstd, /*train=*/true, ctx->saved_data["eps"].toDouble(),
                                              {false, true, true});
      dw = std::get<1>(r);
      db = std::get<2>(r);
    }
    torch::Tensor sums = torch::cat({db, dw});
    all_reduce(sums);
    const torch::Tensor s_dy = sums.narrow(0, 0, c), s_dy_xhat = sums.narrow(0, c, c);
    // dx = k1 dy + k2 x + k3, per channel: one tensor of the input's size, written in place.
    const torch::Tensor k1 = weight * invstd;
    const torch::Tensor k2 = -k1 * invstd * s_dy_xhat / n;
    const torch::Tensor k3 = -k1 * s_dy / n - k2 * mean;
    torch::Tensor dx = dy * k1.view({1, -1, 1, 1});
    dx.addcmul_(x, k2.view({1, -1, 1, 1}));
    dx.add_(k3.view({1, -1, 1, 1}));
    if (counted < x.size(0)) dx.narrow(0, counted, x.size(0) - counted).zero_();  // pads: no gradient
    return {dx, dw, db, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor BatchNorm(torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x) {
  BatchScope* s = current_scope;
  if (!bn.is_training() || !s || !s->all_reduce_sum) return bn.forward(x);
  TORCH_CHECK(bn.options.affine(), "SyncBatchNorm: an affine batch norm is expected");
  const int64_t counted = s->counted < 0 ? x.size(0) : s->counted;
  return SyncBatchNormFunction::apply(x, bn.weight, bn.bias, counted, reinterpret_cast<int64_t>(s->all_reduce_sum),
                                      reinterpret_cast<int64_t>(&bn));
}

torch::Tensor Dropout(torch::nn::DropoutImpl& drop, const torch::Tensor& x) {
  BatchScope* s = current_scope;
  const double p = drop.options.p();
  if (!drop.is_training() || p == 0 || !s || s->dropout_keys.empty()) return drop.forward(x);
  TORCH_CHECK(static_cast<int64_t>(s->dropout_keys.size()) == x.size(0), "BatchScope: ",
              s->dropout_keys.size(), " dropout keys for a batch of ", x.size(0));
  const int call = s->dropout_calls++;
  const int64_t per_sample = x[0].numel();
  torch::Tensor mask = torch::empty(x.sizes(), torch::kFloat);  // owned: backward keeps it
  float* m = mask.data_ptr<float>();
  const float keep = static_cast<float>(1 / (1 - p));
  for (int64_t i = 0; i < x.size(0); ++i) {
    Rng rng(Rng::Derive(s->dropout_keys[i], static_cast<uint64_t>(call)));
    for (int64_t k = 0; k < per_sample; ++k) *m++ = rng.Uniform01() < p ? 0.f : keep;
  }
  return x * mask.to(x.device(), x.scalar_type());  // drawn on the CPU: the same mask on any device
}

}  // namespace graspvs
