#include "graspvs/data/cornell.h"

#include <gtest/gtest.h>

#include <cmath>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace graspvs {
namespace {

using test::SampleDir;
using test::TempDir;

TEST(Cornell, LoadsTheRealSample) {
  const CornellDataset ds = LoadCornell(SampleDir());
  ASSERT_EQ(ds.images.size(), 85u);
  EXPECT_EQ(ds.images.front().id, 100);
  EXPECT_EQ(ds.images.back().id, 184);
  EXPECT_EQ(ds.NumPositives(), 395);  // 396 in the files, one with NaN corners
  EXPECT_EQ(ds.NumNegatives(), 247);
  EXPECT_EQ(ds.NumNanSkipped(), 1);
  EXPECT_EQ(ds.NumObjects(), 23);
  for (const auto& im : ds.images) {
    EXPECT_EQ(im.width, 640);
    EXPECT_EQ(im.height, 480);
    EXPECT_GE(im.object_id, 0);
    for (const auto& c : im.positives)
      for (const auto& p : c) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
  }
  // CRLF and trailing spaces parsed: pcd0100's first rectangle, exactly.
  const CornellImage& first = ds.images[0];
  ASSERT_EQ(first.positives.size(), 4u);
  EXPECT_DOUBLE_EQ(first.positives[0][0].x, 253);
  EXPECT_DOUBLE_EQ(first.positives[0][0].y, 319.7);
  EXPECT_DOUBLE_EQ(first.positives[0][3].y, 345.7);
  EXPECT_EQ(first.category, "remote");
  // pcd0165: rectangle 3 of 3 has NaN corners and is skipped.
  const CornellImage& nan_image = ds.images[ds.IndexOf(165)];
  EXPECT_EQ(nan_image.positives.size(), 2u);
  EXPECT_EQ(nan_image.nan_skipped, 1);
  // pcd0132: its two NaN rectangles were removed upstream; three remain.
  EXPECT_EQ(ds.images[ds.IndexOf(132)].positives.size(), 3u);
  EXPECT_EQ(ds.images[ds.IndexOf(132)].nan_skipped, 0);
  // pcd0154cneg.txt is empty: no negatives, no error.
  EXPECT_EQ(ds.images[ds.IndexOf(154)].negatives.size(), 0u);
}

TEST(Cornell, ReadRectanglesReportsNanBlocks) {
  const RectangleFile f = ReadRectangles(SampleDir() + "/pcd0165cpos.txt");
  EXPECT_EQ(f.rects.size(), 2u);
  ASSERT_EQ(f.nan_skipped.size(), 1u);
  EXPECT_EQ(f.nan_skipped[0], 3);
  const std::string msg = test::ErrorMessage<ParseError>(
      [] { ReadRectangles(SampleDir() + "/pcd0165cpos.txt", /*allow_nan=*/false); });
  EXPECT_NE(msg.find("pcd0165cpos.txt:9:"), std::string::npos) << msg;
}

TEST(Cornell, OriginalSubfolderLayout) {
  TempDir t;
  for (const std::string id : {"0100", "0101"}) {
    t.Copy(SampleDir() + "/pcd" + id + "r.png", "01/pcd" + id + "r.png");
    t.Copy(SampleDir() + "/pcd" + id + "cpos.txt", "01/pcd" + id + "cpos.txt");
  }
  t.Copy(SampleDir() + "/pcd0102r.png", "02/pcd0102r.png");
  t.Copy(SampleDir() + "/pcd0102cpos.txt", "02/pcd0102cpos.txt");
  t.Write("processedData/z.txt", "100 0 remote\n101 0 remote\n101 0 remote\n102 1 stapler\n");
  const CornellDataset ds = LoadCornell(t.path());
  ASSERT_EQ(ds.images.size(), 3u);
  EXPECT_EQ(ds.images[2].id, 102);
  EXPECT_EQ(ds.NumObjects(), 2);   // a repeated z.txt line is fine
  EXPECT_EQ(ds.images[0].negatives.size(), 0u);  // no cneg file: no negatives
}

class BrokenInput : public ::testing::Test {
 protected:
  void SetUp() override {
    t.Copy(SampleDir() + "/pcd0100r.png", "pcd0100r.png");
    t.Write("pcd0100cpos.txt", "1 2\r\n3 4 \r\n5 6\r\n7 8\r\n");
  }
  std::string LoadError() {
    return test::ErrorMessage<Error>([this] { LoadCornell(t.path()); });
  }
  TempDir t;
};

TEST_F(BrokenInput, ValidMinimalFolderLoads) { EXPECT_EQ(LoadError(), ""); }

TEST_F(BrokenInput, LineThatIsNotTwoNumbers) {
  t.Write("pcd0100cpos.txt", "1 2\n3 4\n5 six\n7 8\n");
  const std::string msg = LoadError();
  EXPECT_NE(msg.find("pcd0100cpos.txt:3: expected two numbers"), std::string::npos) << msg;
  t.Write("pcd0100cpos.txt", "1 2\n3 4 9\n5 6\n7 8\n");
  EXPECT_NE(LoadError().find("pcd0100cpos.txt:2:"), std::string::npos);
  t.Write("pcd0100cpos.txt", "1 2\n3\n5 6\n7 8\n");
  EXPECT_NE(LoadError().find("pcd0100cpos.txt:2:"), std::string::npos);
  t.Write("pcd0100cpos.txt", "1 2\n3 inf\n5 6\n7 8\n");
  EXPECT_NE(LoadError().find("pcd0100cpos.txt:2:"), std::string::npos);
  // Finite but absurd: refused (identical rectangles at 1e155 px would score Jaccard 0).
  t.Write("pcd0100cpos.txt", "1 2\n3 4\n1e155 6\n7 8\n");
  EXPECT_NE(LoadError().find("pcd0100cpos.txt:3: corner '1e155 6' lies outside +-1e6 px"), std::string::npos)
      << LoadError();
}

TEST_F(BrokenInput, IncompleteRectangle) {
  t.Write("pcd0100cpos.txt", "1 2\n3 4\n5 6\n7 8\n9 10\n11 12\n");
  const std::string msg = LoadError();
  EXPECT_NE(msg.find("pcd0100cpos.txt:6: incomplete rectangle"), std::string::npos) << msg;
}

TEST_F(BrokenInput, NoUsableRectangle) {
  t.Write("pcd0100cpos.txt", "NaN NaN\n3 4\n5 6\n7 8\n");
  EXPECT_NE(LoadError().find("pcd0100cpos.txt: no usable rectangle"), std::string::npos);
  t.Write("pcd0100cpos.txt", "\r\n");
  EXPECT_NE(LoadError().find("pcd0100cpos.txt: no usable rectangle"), std::string::npos);
}

TEST_F(BrokenInput, BadNegativeFileIsAnErrorToo) {
  t.Write("pcd0100cneg.txt", "1 2\n3 x\n");
  EXPECT_NE(LoadError().find("pcd0100cneg.txt:2:"), std::string::npos);
}

TEST_F(BrokenInput, ImageThatDoesNotDecode) {
  t.Write("pcd0100r.png", "this is not a PNG");
  const std::string msg = LoadError();
  EXPECT_NE(msg.find("pcd0100r.png: not an image OpenCV can decode"), std::string::npos) << msg;
}

TEST_F(BrokenInput, MissingLabelFile) {
  t.Copy(SampleDir() + "/pcd0101r.png", "pcd0101r.png");
  EXPECT_NE(LoadError().find("pcd0101cpos.txt is missing"), std::string::npos);
}

TEST_F(BrokenInput, EmptyFolder) {
  TempDir empty;
  EXPECT_NE(test::ErrorMessage<DataError>([&] { LoadCornell(empty.path()); }).find("no Cornell images"),
            std::string::npos);
  EXPECT_NE(test::ErrorMessage<DataError>([&] { LoadCornell(empty / "nope"); }).find("not a directory"),
            std::string::npos);
}

TEST_F(BrokenInput, DuplicateImageId) {
  t.Copy(SampleDir() + "/pcd0100r.png", "01/pcd0100r.png");
  t.Copy(SampleDir() + "/pcd0100cpos.txt", "01/pcd0100cpos.txt");
  EXPECT_NE(LoadError().find("appears twice"), std::string::npos);
}

TEST_F(BrokenInput, ObjectMapProblems) {
  t.Write("z.txt", "101 0 remote\n");
  EXPECT_NE(LoadError().find("z.txt: no line for image 100"), std::string::npos);
  t.Write("z.txt", "100 0 remote\n100 1 remote\n");
  EXPECT_NE(LoadError().find("z.txt:2: image 100 mapped to object 1"), std::string::npos);
  t.Write("z.txt", "100 remote\n");
  EXPECT_NE(LoadError().find("z.txt:1: expected 'image_id object_id category'"),
            std::string::npos);
}

}  // namespace
}  // namespace graspvs
