#include "graspvs/models/checkpoint_meta.h"

#include <gtest/gtest.h>

#include "graspvs/common/error.h"

namespace graspvs {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseCheckpointMeta(text, "c.pt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CheckpointMeta, RoundTrips) {
  CheckpointMeta m;
  m.step = 1234567890123;
  m.epoch = 7;
  m.batch_in_epoch = 42;
  m.best_score = 0.8125;
  m.lr = 0.0005;
  m.val = {{"score", 0.8125}, {"val_loss", 0.041}};
  m.weights_crc32 = 0xdeadbeefu;
  const CheckpointMeta back = ParseCheckpointMeta(CheckpointMetaJson(m), "c.pt");
  EXPECT_EQ(back.step, 1234567890123);
  EXPECT_EQ(back.epoch, 7);
  EXPECT_EQ(back.batch_in_epoch, 42);
  EXPECT_EQ(back.best_score, 0.8125);
  EXPECT_EQ(back.lr, 0.0005);
  EXPECT_EQ(back.val["val_loss"].get<double>(), 0.041);
  ASSERT_TRUE(back.weights_crc32.has_value());
  EXPECT_EQ(*back.weights_crc32, 0xdeadbeefu);
  EXPECT_EQ(CheckpointMetaJson(back), CheckpointMetaJson(m));
}

TEST(CheckpointMeta, OlderRecordsAndNonFiniteScores) {
  // No checksum (written before it existed) and a best score of -inf, which JSON writes as null.
  const CheckpointMeta m = ParseCheckpointMeta(
      R"({"format":"graspvs-checkpoint-1","step":3,"epoch":0,"batch_in_epoch":3,"best_score":null,"lr":0.002,"val":null})",
      "c.pt");
  EXPECT_FALSE(m.weights_crc32.has_value());
  EXPECT_EQ(m.best_score, -1e300);
  EXPECT_EQ(m.step, 3);
}

TEST(CheckpointMeta, DamagedRecordsNameThePathAndTheField) {
  const std::string ok = R"("format":"graspvs-checkpoint-1","epoch":0,"batch_in_epoch":0,"lr":0.1)";
  EXPECT_EQ(ErrorOf("{\"step\": 1,"), "c.pt: not a graspvs checkpoint (its meta record is not a JSON object)");
  EXPECT_EQ(ErrorOf("[1, 2]"), "c.pt: not a graspvs checkpoint (its meta record is not a JSON object)");
  EXPECT_EQ(ErrorOf(R"({"format": 3})"), "c.pt: unknown checkpoint format 3 (this graspvs reads graspvs-checkpoint-1)");
  EXPECT_EQ(ErrorOf("{}"), "c.pt: unknown checkpoint format (none) (this graspvs reads graspvs-checkpoint-1)");
  EXPECT_EQ(ErrorOf("{" + ok + "}"), "c.pt: damaged checkpoint metadata: no 'step'");
  EXPECT_EQ(ErrorOf("{" + ok + R"(,"step":-1})"),
            "c.pt: damaged checkpoint metadata: 'step' must be a whole number in [0, 9223372036854775807], got -1");
  EXPECT_EQ(ErrorOf("{" + ok + R"(,"step":"7"})"),
            "c.pt: damaged checkpoint metadata: 'step' must be a whole number in [0, 9223372036854775807], got \"7\"");
  EXPECT_EQ(ErrorOf("{" + ok + R"(,"step":18446744073709551615})"),
            "c.pt: damaged checkpoint metadata: 'step' must be a whole number in [0, 9223372036854775807], got 18446744073709551615");
  const std::string counters = R"("format":"graspvs-checkpoint-1","step":1,"batch_in_epoch":0)";
  EXPECT_EQ(ErrorOf("{" + counters + R"(,"epoch":4294967296,"lr":0.1})"),
            "c.pt: damaged checkpoint metadata: 'epoch' must be a whole number in [0, 2147483647], got 4294967296");
  EXPECT_EQ(ErrorOf("{" + counters + R"(,"epoch":1,"lr":-0.1})"),
            "c.pt: damaged checkpoint metadata: 'lr' must be a finite number >= 0, got -0.1");
  EXPECT_EQ(ErrorOf("{" + counters + R"(,"epoch":1})"), "c.pt: damaged checkpoint metadata: 'lr' must be a finite number >= 0");
  const std::string base = R"("format":"graspvs-checkpoint-1","step":1,"epoch":1,"batch_in_epoch":0,"lr":0.1)";
  EXPECT_EQ(ErrorOf("{" + base + R"(,"best_score":"high"})"),
            "c.pt: damaged checkpoint metadata: 'best_score' must be a number, got \"high\"");
  EXPECT_EQ(ErrorOf("{" + base + R"(,"val":[1]})"), "c.pt: damaged checkpoint metadata: 'val' must be an object, got [1]");
  EXPECT_EQ(ErrorOf("{" + base + R"(,"weights_crc32":4294967296})"),
            "c.pt: damaged checkpoint metadata: 'weights_crc32' must be a 32-bit unsigned number, got 4294967296");
  EXPECT_EQ(ErrorOf("{" + base + R"(,"weights_crc32":-5})"),
            "c.pt: damaged checkpoint metadata: 'weights_crc32' must be a 32-bit unsigned number, got -5");
  EXPECT_EQ(ErrorOf("{" + base + "}"), "");
}

}  // namespace
}  // namespace graspvs
