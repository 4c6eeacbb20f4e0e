#include "graspvs/data/shard.h"

#include <gtest/gtest.h>

#include <numeric>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace graspvs {
namespace {

// 23 entries in batches of 7 over 3 ranks: batches 7, 7, 7, 2; slices of 2, 2, 3 and 0, 1, 1.
TEST(Shard, EveryEntryOfEveryBatchOnOneRankAndEveryRankInEveryBatch) {
  std::vector<int64_t> order(23);
  std::iota(order.begin(), order.end(), 100);
  std::vector<ShardPlan> plans;
  for (int r = 0; r < 3; ++r) plans.push_back(PlanShard(order, 7, r, 3));
  for (const ShardPlan& p : plans) {
    EXPECT_EQ(p.local_batch, 3);
    ASSERT_EQ(p.NumBatches(), 4);
    EXPECT_EQ(p.global, (std::vector<int>{7, 7, 7, 2}));
    EXPECT_EQ(p.order.size(), 3u * 3 + 1);  // every batch full but the last, of ceil(2 / 3)
  }
  EXPECT_EQ(plans[0].counted, (std::vector<int>{2, 2, 2, 0}));
  EXPECT_EQ(plans[1].counted, (std::vector<int>{2, 2, 2, 1}));
  EXPECT_EQ(plans[2].counted, (std::vector<int>{3, 3, 3, 1}));
  for (int64_t b = 0; b < 4; ++b) {
    std::vector<int64_t> seen;  // the counted entries of batch b, rank after rank
    for (const ShardPlan& p : plans)
      for (int i = 0; i < p.counted[b]; ++i) seen.push_back(p.order[b * p.local_batch + i]);
    const std::vector<int64_t> want(order.begin() + b * 7, order.begin() + std::min<int64_t>(23, b * 7 + 7));
    EXPECT_EQ(seen, want) << "batch " << b;
  }
  EXPECT_EQ(plans[0].order[0], 100);  // a pad repeats an entry of its batch
  EXPECT_EQ(plans[0].order[2], 100);
  EXPECT_EQ(plans[0].order[9], 121);  // rank 0's last batch: only a pad (the batch's first)
  // Alone, the plan is the order itself.
  const ShardPlan one = PlanShard(order, 7, 0, 1);
  EXPECT_EQ(one.order, order);
  EXPECT_EQ(one.counted, one.global);
  EXPECT_NE(test::ErrorMessage<OptionError>([&] { PlanShard(order, 2, 0, 3); }).find("train.batch_size 2"),
            std::string::npos);
  EXPECT_THROW(PlanShard(order, 7, 3, 3), Error);
}

}  // namespace
}  // namespace graspvs
