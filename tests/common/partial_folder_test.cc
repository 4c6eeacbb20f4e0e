#include "graspvs/common/partial_folder.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

TEST(PartialFolder, ItemsMarkedByAnyPartAreCollectedInOrderThenRenamed) {
  test::TempDir tmp;
  const PartialFolder f(tmp / "sub/../out");
  EXPECT_EQ(f.out(), tmp / "out");
  EXPECT_EQ(f.tmp(), tmp / "out.partial");
  EXPECT_THROW(f.RequireBegun(), Error);
  fs::create_directories(f.tmp() + "/stale");  // a killed run's leftovers go
  f.Begin();
  EXPECT_FALSE(fs::exists(f.tmp() + "/stale"));
  f.RequireBegun();
  tmp.Write("out.partial/.parts/3.json.tmp", "{\"item\"");  // a mark half-written does not count
  f.MarkDone(2, {{"item", 2}});
  f.MarkDone(0, {{"item", 0}});
  EXPECT_EQ(f.CountDone(), 2);
  EXPECT_NE(test::ErrorMessage([&] { f.Collect(3, "scene"); }).find("scene 1 was not made by any part"),
            std::string::npos);
  f.MarkDone(1, {{"item", 1}, {"pi", 3.141592653589793}});
  const std::vector<nlohmann::json> got = f.Collect(3, "scene");
  ASSERT_EQ(got.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(got[i]["item"], i);
  EXPECT_EQ(got[1]["pi"].get<double>(), 3.141592653589793);  // numbers survive exactly
  tmp.Write("out.partial/result.txt", "r");
  fs::create_directories(tmp / "out");  // an empty folder is replaced
  f.Commit();
  EXPECT_FALSE(fs::exists(f.tmp()));
  EXPECT_EQ(test::Slurp(tmp / "out/result.txt"), "r");
  EXPECT_FALSE(fs::exists(tmp / "out/.parts"));
  EXPECT_THROW(f.Begin(), Error);  // out is not empty now
  const PartialFolder g(tmp / "other");
  g.Begin();
  g.Abandon();
  EXPECT_FALSE(fs::exists(g.tmp()));
  EXPECT_FALSE(fs::exists(g.out()));
}

// The free-space check asks the disk of the nearest folder that exists, and names out, the need
// and what is free when the need is more than the disk has.
TEST(PartialFolder, RequireFreeSpaceRefusesMoreThanTheDiskHas) {
  test::TempDir tmp;
  const PartialFolder f(tmp / "not/made/yet");
  const std::uintmax_t available = fs::space(tmp.path()).available;
  ASSERT_GT(available, 1000u);
  f.RequireFreeSpace(1000, "the step");  // no throw
  const std::string msg = test::ErrorMessage([&] { f.RequireFreeSpace(available + (std::uintmax_t(1) << 50), "the step"); });
  EXPECT_EQ(msg.rfind(tmp / "not/made/yet: the step needs about ", 0), 0u) << msg;
  EXPECT_NE(msg.find(" GB free on " + tmp.path()), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(tmp / "not"));  // nothing made
}

}  // namespace
}  // namespace graspvs
