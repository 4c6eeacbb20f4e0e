#include "graspvs/models/precision.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace graspvs {
namespace {

TEST(Precision, ParsesItsNames) {
  Precision p = Precision::kBFloat16;
  ASSERT_TRUE(ParsePrecision("float32", &p));
  EXPECT_EQ(p, Precision::kFloat32);
  ASSERT_TRUE(ParsePrecision("bfloat16", &p));
  EXPECT_EQ(p, Precision::kBFloat16);
  // auto: bfloat16 only on a CPU that computes it natively.
  ASSERT_TRUE(ParsePrecision("auto", &p, /*has_bf16=*/false));
  EXPECT_EQ(p, Precision::kFloat32);
  ASSERT_TRUE(ParsePrecision("auto", &p, /*has_bf16=*/true));
  EXPECT_EQ(p, Precision::kBFloat16);
  ASSERT_TRUE(ParsePrecision("auto", &p));
  EXPECT_EQ(p, CpuHasBf16() ? Precision::kBFloat16 : Precision::kFloat32);
  p = Precision::kBFloat16;
  EXPECT_FALSE(ParsePrecision("float16", &p));
  EXPECT_EQ(p, Precision::kBFloat16);  // untouched
  EXPECT_STREQ(ToString(Precision::kFloat32), "float32");
}

// Under the bfloat16 guard a convolution and a linear layer compute in bfloat16 from float32
// weights, and the gradient reaches the float32 weights; outside it (and after a nested guard
// ends) everything is float32 again.
TEST(Precision, GuardRunsConvolutionsInBFloat16AndEnds) {
  torch::manual_seed(0);
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(3, 8, 3));
  torch::nn::Linear fc(8, 2);
  const torch::Tensor x = torch::randn({2, 3, 5, 5});
  const auto forward = [&] { return fc(conv(x).mean({2, 3})); };
  const torch::Tensor f32 = forward();
  torch::Tensor bf16;
  {
    const PrecisionGuard outer(Precision::kBFloat16);
    { const PrecisionGuard inner(Precision::kBFloat16); }
    { const PrecisionGuard none(Precision::kFloat32); }
    bf16 = forward();  // still bfloat16 after the nested guards
  }
  EXPECT_EQ(f32.scalar_type(), torch::kFloat);
  EXPECT_EQ(bf16.scalar_type(), torch::kBFloat16);
  EXPECT_FALSE(torch::equal(bf16.to(torch::kFloat), f32));
  EXPECT_TRUE(torch::allclose(bf16.to(torch::kFloat), f32, 0.02, 0.02));
  EXPECT_EQ(forward().scalar_type(), torch::kFloat);
  bf16.to(torch::kFloat).sum().backward();
  ASSERT_TRUE(conv->weight.grad().defined());
  EXPECT_EQ(conv->weight.grad().scalar_type(), torch::kFloat);
  EXPECT_EQ(conv->weight.scalar_type(), torch::kFloat);
}

}  // namespace
}  // namespace graspvs
