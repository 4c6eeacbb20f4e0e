#include "graspvs/common/files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

int Entries(const std::string& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(Files, TempNamesAreUniqueHiddenAndKeepTheExtension) {
  const std::string a = TempPathFor("/x/y/overlay.jpg"), b = TempPathFor("/x/y/overlay.jpg");
  EXPECT_NE(a, b);
  EXPECT_EQ(fs::path(a).parent_path(), "/x/y");
  EXPECT_EQ(fs::path(a).extension(), ".jpg");
  EXPECT_EQ(fs::path(a).filename().string()[0], '.');
}

TEST(Files, JsonRoundTripAndReplace) {
  test::TempDir tmp;
  WriteJsonFile(tmp / "a.json", {{"k", 1}});
  WriteJsonFile(tmp / "a.json", {{"k", 2}, {"v", {1.5, 2.5}}});
  const nlohmann::json j = ReadJsonFile(tmp / "a.json");
  EXPECT_EQ(j["k"], 2);
  EXPECT_DOUBLE_EQ(j["v"][1].get<double>(), 2.5);
  EXPECT_EQ(Entries(tmp.path()), 1);  // nothing beside it
}

TEST(Files, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  test::TempDir tmp;
  WriteTextFile(tmp / "keep.txt", "old");
  EXPECT_THROW(WriteAtomically(tmp / "keep.txt", [](const std::string& t) {
                 std::ofstream(t) << "half";
                 throw Error("disk full");
               }),
               Error);
  std::ifstream in(tmp / "keep.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "old");
  EXPECT_EQ(Entries(tmp.path()), 1);
  // A folder that does not exist: an Error naming the target.
  try {
    WriteTextFile(tmp / "no/such/dir/x.txt", "x");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/x.txt"), std::string::npos) << e.what();
  }
}

TEST(Files, ReadErrorsNameTheFile) {
  test::TempDir tmp;
  EXPECT_THROW(ReadJsonFile(tmp / "missing.json"), Error);
  tmp.Write("bad.json", "{not json");
  try {
    ReadJsonFile(tmp / "bad.json");
    ADD_FAILURE();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspvs
