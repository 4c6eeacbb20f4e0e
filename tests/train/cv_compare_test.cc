#include "graspvs/train/cv_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "graspvs/common/files.h"
#include "graspvs/common/stats.h"
#include "test_util.h"

namespace graspvs {
namespace {

using test::ErrorMessage;
using test::TempDir;

// A cv folder as `graspvs cv` leaves it: cv.json, folds.json and fold_<k>/score.json, here with
// `folds` folds of the given images and outcomes (fold k: the images at k, k + folds, ...).
void WriteCv(const std::string& dir, const std::vector<std::pair<int, bool>>& images, int folds,
             const nlohmann::json& fold_ids) {
  std::filesystem::create_directories(dir);
  WriteJsonFile(dir + "/cv.json", {{"folds", folds}});
  WriteJsonFile(dir + "/folds.json", {{"folds", fold_ids}});
  for (int k = 0; k < folds; ++k) {
    nlohmann::json per = nlohmann::json::array();
    for (size_t i = k; i < images.size(); i += folds)
      per.push_back({{"id", images[i].first}, {"success", images[i].second}, {"object", images[i].first / 2},
                     {"category", "cat" + std::to_string(images[i].first)}});
    std::filesystem::create_directories(dir + "/fold_" + std::to_string(k));
    WriteJsonFile(dir + "/fold_" + std::to_string(k) + "/score.json", {{"per_image", per}});
  }
}

TEST(CvCompare, CountsTheImagesEachGotRightAndTheirMcNemarP) {
  TempDir t;
  // Ten images; A right on 0-7, B right on 0-3 and 8: both 4, A only 4, B only 1, neither 1.
  std::vector<std::pair<int, bool>> a, b;
  for (int id = 0; id < 10; ++id) {
    a.push_back({100 + id, id < 8});
    b.push_back({100 + id, id < 4 || id == 8});
  }
  std::reverse(b.begin(), b.end());  // another order and another fold layout: paired by id
  WriteCv(t / "a", a, 2, {{1, 2}, {3}});
  WriteCv(t / "b", b, 3, {{1, 2}, {3}});
  const nlohmann::json r = CompareCrossValidations(t / "a", t / "b");
  EXPECT_EQ(r["images"], 10);
  EXPECT_EQ(r["a"]["correct"], 8);
  EXPECT_EQ(r["b"]["correct"], 5);
  EXPECT_EQ(r["both"], 4);
  EXPECT_EQ(r["only_a"], 4);
  EXPECT_EQ(r["only_b"], 1);
  EXPECT_EQ(r["neither"], 1);
  EXPECT_DOUBLE_EQ(r["p_exact"].get<double>(), McNemarExactP(4, 1));
  EXPECT_NEAR(r["p_exact"].get<double>(), 2 * (1 + 5) / 32.0, 1e-12);  // 0.375: no evidence
  EXPECT_TRUE(r["same_folds"].get<bool>());
  ASSERT_EQ(r["discordant"].size(), 5u);
  EXPECT_EQ(r["discordant"][0]["id"], 104);
  EXPECT_EQ(r["discordant"][0]["category"], "cat104");
  EXPECT_TRUE(r["discordant"][0]["a"].get<bool>());
  EXPECT_FALSE(r["discordant"][4]["a"].get<bool>());  // image 108: B's
  EXPECT_EQ(r["discordant"][4]["id"], 108);
  // A folder against itself: no disagreement, p 1.
  const nlohmann::json same = CompareCrossValidations(t / "a", t / "a");
  EXPECT_EQ(same["only_a"].get<int>() + same["only_b"].get<int>(), 0);
  EXPECT_EQ(same["p_exact"], 1.0);
  WriteCv(t / "c", b, 3, {{1}, {2, 3}});
  EXPECT_FALSE(CompareCrossValidations(t / "a", t / "c")["same_folds"].get<bool>());
}

TEST(CvCompare, RefusesFoldersThatAreNotFinishedCvsOfTheSameImages) {
  TempDir t;
  WriteCv(t / "a", {{1, true}, {2, false}, {3, true}}, 3, {{1}, {2}, {3}});
  WriteCv(t / "b", {{1, true}, {2, true}, {4, true}}, 3, {{1}, {2}, {4}});
  EXPECT_EQ(ErrorMessage([&] { CompareCrossValidations(t / "a", t / "b"); }),
            t / "b" + ": image 3 of " + t / "a" + " is not scored here (not the same images)");
  WriteCv(t / "d", {{1, true}, {2, true}, {3, true}, {4, false}}, 2, {{1}, {2}});
  EXPECT_EQ(ErrorMessage([&] { CompareCrossValidations(t / "a", t / "d"); }),
            t / "a" + " scored 3 images, " + t / "d" + " 4: not the same images");
  EXPECT_EQ(ErrorMessage([&] { CompareCrossValidations(t / "a", t / "none"); }),
            t / "none" + ": not a finished cv folder (no cv.json; `graspvs cv --resume` finishes one)");
  std::filesystem::remove(t / "a/fold_1/score.json");  // a fold not scored yet
  EXPECT_EQ(ErrorMessage([&] { CompareCrossValidations(t / "a", t / "a"); }),
            t / "a/fold_1/score.json" + ": missing (the cv's fold 1 is not scored)");
  t.Write("e/cv.json", R"({"folds": 1})");
  t.Write("e/fold_0/score.json", R"({"per_image": [{"id": 1, "success": 1}]})");
  EXPECT_EQ(ErrorMessage([&] { CompareCrossValidations(t / "e", t / "e"); }),
            t / "e/fold_0/score.json" + ": a per_image entry without an integer \"id\" and a boolean \"success\"");
}

}  // namespace
}  // namespace graspvs
