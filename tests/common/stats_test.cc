#include "graspvs/common/stats.h"

#include <gtest/gtest.h>

namespace graspvs {
namespace {

// Hand values: centre (p + z^2/2n) / (1 + z^2/n), half-width z / (1 + z^2/n) sqrt(p(1-p)/n + z^2/4n^2).
TEST(Wilson, HandValues) {
  auto [lo, hi] = WilsonInterval(5, 10);
  EXPECT_NEAR(lo, 0.236593, 1e-5);
  EXPECT_NEAR(hi, 0.763407, 1e-5);
  std::tie(lo, hi) = WilsonInterval(0, 10);  // never below 0, not the normal approximation's [0, 0]
  EXPECT_NEAR(lo, 0.0, 1e-12);
  EXPECT_NEAR(hi, 0.277533, 1e-5);
  std::tie(lo, hi) = WilsonInterval(85, 85);
  EXPECT_NEAR(lo, 0.956761, 1e-5);
  EXPECT_NEAR(hi, 1.0, 1e-12);
  std::tie(lo, hi) = WilsonInterval(68, 85);  // 80 %
  EXPECT_NEAR(lo, 0.703, 1e-3);
  EXPECT_NEAR(hi, 0.871, 1e-3);
  std::tie(lo, hi) = WilsonInterval(0, 0);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
}

// Hand values: min(1, 2 sum_{i <= min} C(n, i) / 2^n), n the images they disagree on.
TEST(Stats, McNemarExactPByHand) {
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);  // they agree everywhere
  EXPECT_DOUBLE_EQ(McNemarExactP(5, 0), 2.0 / 32);
  EXPECT_DOUBLE_EQ(McNemarExactP(10, 0), 2.0 / 1024);
  EXPECT_NEAR(McNemarExactP(6, 2), 2 * (1 + 8 + 28) / 256.0, 1e-12);
  EXPECT_NEAR(McNemarExactP(4, 2), 0.6875, 1e-12);
  EXPECT_NEAR(McNemarExactP(2, 4), 0.6875, 1e-12);  // symmetric
  EXPECT_DOUBLE_EQ(McNemarExactP(1, 1), 1.0);  // 2 x 3 / 4 = 1.5, capped
  EXPECT_NEAR(McNemarExactP(300, 250), 0.0365787455, 1e-9);  // C(550, i) is far beyond a double
}

TEST(Stats, MedianOfOddAndEvenCountsInAnyOrder) {
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({10, -4, 7, 1}), 4);  // (1 + 7) / 2
  EXPECT_EQ(Median({5}), 5);
  EXPECT_EQ(Median({2, 2, 9, 2}), 2);
  EXPECT_EQ(Median({}), 0);
}

}  // namespace
}  // namespace graspvs
