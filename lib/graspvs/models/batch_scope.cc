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

torch::Tensor BatchNorm(torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x) {
  BatchScope* s = current_scope;
  if (!bn.is_training() || !s || !s->all_reduce_sum) return bn.forward(x);
  // Two passes (mean, then the centred squares), each one sum over the ranks: the variance of
  // E[x^2] - E[x]^2 would lose the digits that keep N processes equal to one.
  const int64_t counted = s->counted < 0 ? x.size(0) : s->counted;
  const torch::Tensor real = x.narrow(0, 0, counted);
  const std::vector<int64_t> reduce = {0, 2, 3};
  const int64_t c = x.size(1);
  const torch::Tensor local = torch::cat(
      {real.sum(reduce), torch::full({1}, static_cast<double>(counted * x.size(2) * x.size(3)), x.options())});
  const torch::Tensor stats = s->all_reduce_sum(local);  // [sums of C channels, count]
  const double n = stats[c].item<double>();
  const torch::Tensor mean = stats.narrow(0, 0, c) / n;
  const torch::Tensor centred = x - mean.view({1, -1, 1, 1});
  const torch::Tensor var = s->all_reduce_sum(centred.narrow(0, 0, counted).square().sum(reduce)) / n;
  const auto& o = bn.options;
  {
    torch::NoGradGuard no_grad;
    const double m = o.momentum().value_or(0.1);
    bn.running_mean.mul_(1 - m).add_(mean.detach(), m);
    bn.running_var.mul_(1 - m).add_(var.detach() * (n / std::max(n - 1, 1.0)), m);
    bn.num_batches_tracked.add_(1);
  }
  torch::Tensor y = centred * torch::rsqrt(var + o.eps()).view({1, -1, 1, 1});
  if (o.affine()) y = y * bn.weight.view({1, -1, 1, 1}) + bn.bias.view({1, -1, 1, 1});
  return y;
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
  return x * mask.to(x.dtype());
}

}  // namespace graspvs
