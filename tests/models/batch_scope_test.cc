// The data-parallel forms of batch norm and dropout (models/batch_scope.h), in one process: with
// a sum over ranks that is the identity (a world of one), batch norm must be LibTorch's, on the
// counted samples only; keyed dropout must give a sample the same mask wherever it sits.
#include "graspvs/models/batch_scope.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace graspvs {
namespace {

const AllReduceSum kWorldOfOne = [](torch::Tensor&) {};  // the sum over one rank

TEST(BatchScope, BatchNormOverTheWorldIsLibTorchsOnTheCountedSamples) {
  torch::manual_seed(5);
  torch::nn::BatchNorm2d ours(7), theirs(7);
  {
    torch::NoGradGuard g;
    ours->weight.uniform_(0.5, 1.5);
    ours->bias.uniform_(-0.3, 0.3);
    theirs->weight.copy_(ours->weight);
    theirs->bias.copy_(ours->bias);
  }
  ours->train();
  theirs->train();
  const torch::Tensor x = (torch::randn({5, 7, 6, 4}) * 3 + 1).requires_grad_();
  const torch::Tensor w = torch::randn({3, 7, 6, 4});  // a loss on the 3 counted samples only
  BatchScope scope;
  scope.all_reduce_sum = &kWorldOfOne;
  scope.counted = 3;
  torch::Tensor y;
  {
    const BatchScopeGuard guard(&scope);
    y = BatchNorm(*ours, x);
  }
  (y.narrow(0, 0, 3) * w).sum().backward();

  const torch::Tensor x3 = x.detach().narrow(0, 0, 3).clone().requires_grad_();
  const torch::Tensor ref = theirs->forward(x3);
  (ref * w).sum().backward();
  EXPECT_LT((y.narrow(0, 0, 3) - ref).abs().max().item<double>(), 1e-5);
  EXPECT_LT((x.grad().narrow(0, 0, 3) - x3.grad()).abs().max().item<double>(), 1e-5);
  EXPECT_EQ(x.grad().narrow(0, 3, 2).abs().max().item<double>(), 0.0);  // pads: in no statistic, no loss
  EXPECT_LT((ours->weight.grad() - theirs->weight.grad()).abs().max().item<double>(), 1e-4);
  EXPECT_LT((ours->bias.grad() - theirs->bias.grad()).abs().max().item<double>(), 1e-4);
  EXPECT_LT((ours->running_mean - theirs->running_mean).abs().max().item<double>(), 1e-6);
  EXPECT_LT((ours->running_var - theirs->running_var).abs().max().item<double>(), 1e-5);
  EXPECT_EQ(ours->num_batches_tracked.item<int64_t>(), 1);
  EXPECT_GT(ours->running_var.max().item<double>(), 1.0);  // moved from 1 toward the batch's 9

  // Without a scope (or in eval mode) it is LibTorch's own layer.
  ours->eval();
  theirs->eval();
  {
    torch::NoGradGuard g;
    theirs->running_mean.copy_(ours->running_mean);
    theirs->running_var.copy_(ours->running_var);
  }
  const BatchScopeGuard guard(&scope);
  EXPECT_TRUE(torch::equal(BatchNorm(*ours, x.detach()), theirs->forward(x.detach())));
}

TEST(BatchScope, DropoutMasksFollowTheSampleNotItsPlaceInTheBatch) {
  torch::nn::Dropout drop(0.5);
  drop->train();
  const torch::Tensor x = torch::ones({3, 4000});
  BatchScope a, b;
  a.dropout_keys = {11, 22, 33};
  b.dropout_keys = {33, 11};
  torch::Tensor ya, yb;
  {
    const BatchScopeGuard guard(&a);
    ya = Dropout(*drop, x);
  }
  {
    const BatchScopeGuard guard(&b);
    yb = Dropout(*drop, x.narrow(0, 0, 2));
  }
  EXPECT_TRUE(torch::equal(ya[2], yb[0]));  // key 33, first or last
  EXPECT_TRUE(torch::equal(ya[0], yb[1]));  // key 11
  EXPECT_FALSE(torch::equal(ya[0], ya[1]));
  // LibTorch's scaling: kept values are 1 / (1 - p), about half are kept.
  const double kept = (ya > 0).to(torch::kFloat).mean().item<double>();
  EXPECT_NEAR(kept, 0.5, 0.03);
  EXPECT_DOUBLE_EQ(ya.max().item<double>(), 2.0);
  // The k-th dropout of a forward draws another mask for the same sample.
  {
    const BatchScopeGuard guard(&a);
    const torch::Tensor first = Dropout(*drop, x), second = Dropout(*drop, x);
    EXPECT_TRUE(torch::equal(first, ya));
    EXPECT_FALSE(torch::equal(first, second));
  }
  a.dropout_keys = {1, 2};  // a batch of 3 with 2 keys: a bug, said at once
  const BatchScopeGuard guard(&a);
  EXPECT_THROW(Dropout(*drop, x), c10::Error);
  drop->eval();
  EXPECT_TRUE(torch::equal(Dropout(*drop, x), x));
}

}  // namespace
}  // namespace graspvs
