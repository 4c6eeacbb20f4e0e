#include "graspvs/data/splits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace graspvs {
namespace {

const CornellDataset& Sample() {
  static const CornellDataset ds = LoadCornell(test::SampleDir());
  return ds;
}

std::set<int> ObjectsOf(const std::vector<int>& ids) {
  std::set<int> out;
  for (int id : ids) out.insert(Sample().images[Sample().IndexOf(id)].object_id);
  return out;
}

void ExpectPartition(const Splits& s, size_t n) {
  std::set<int> all;
  for (const auto* v : {&s.train, &s.val, &s.test})
    for (int id : *v) EXPECT_TRUE(all.insert(id).second) << "image " << id << " in two splits";
  EXPECT_EQ(all.size(), n);
}

TEST(Splits, ImageWiseSizesAndDisjointness) {
  SplitOptions o;
  o.seed = 3;
  const Splits s = MakeSplits(Sample(), o);
  ExpectPartition(s, 85);
  EXPECT_EQ(s.test.size(), 13u);  // round(0.15 * 85)
  EXPECT_EQ(s.val.size(), 1u);    // round(0.01 * 85)
  EXPECT_EQ(s.train.size(), 71u);
}

TEST(Splits, ObjectWiseKeepsEveryObjectInOneSplit) {
  SplitOptions o;
  o.mode = SplitMode::kObjectWise;
  for (uint64_t seed : {0, 1, 2, 3}) {
    o.seed = seed;
    const Splits s = MakeSplits(Sample(), o);
    ExpectPartition(s, 85);
    const auto tr = ObjectsOf(s.train), va = ObjectsOf(s.val), te = ObjectsOf(s.test);
    EXPECT_EQ(te.size(), 3u);  // round(0.15 * 23)
    EXPECT_EQ(va.size(), 1u);  // round(0.01 * 23) = 0, raised to one
    EXPECT_EQ(tr.size(), 19u);
    for (int obj : te) EXPECT_FALSE(tr.count(obj) || va.count(obj)) << "object " << obj;
    for (int obj : va) EXPECT_FALSE(tr.count(obj)) << "object " << obj;
  }
}

TEST(Splits, ReproducibleUnderASeedAndDifferentAcrossSeeds) {
  SplitOptions o;
  o.seed = 11;
  const Splits a = MakeSplits(Sample(), o), b = MakeSplits(Sample(), o);
  EXPECT_EQ(a.train, b.train);
  EXPECT_EQ(a.test, b.test);
  o.seed = 12;
  EXPECT_NE(MakeSplits(Sample(), o).test, a.test);
}

TEST(Splits, FileRoundTripAndValidation) {
  test::TempDir t;
  SplitOptions o;
  o.mode = SplitMode::kObjectWise;
  o.seed = 5;
  const Splits s = MakeSplits(Sample(), o);
  WriteSplits(s, t / "splits.json");
  const Splits r = ReadSplits(t / "splits.json", Sample());
  EXPECT_EQ(r.mode, SplitMode::kObjectWise);
  EXPECT_EQ(r.seed, 5u);
  EXPECT_EQ(r.train, s.train);
  EXPECT_EQ(r.val, s.val);
  EXPECT_EQ(r.test, s.test);

  auto error_of = [&](const std::string& content) {
    t.Write("bad.json", content);
    try {
      ReadSplits(t / "bad.json", Sample());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("{\"mode\": \"iw\"}").find("not a split file"), std::string::npos);
  EXPECT_NE(error_of("{\"mode\": \"xx\", \"seed\": 0, \"train\": [], \"val\": [], \"test\": []}")
                .find("split mode must be"),
            std::string::npos);
  EXPECT_NE(error_of("{\"mode\": \"iw\", \"seed\": 0, \"train\": [100], \"val\": [], \"test\": [999]}")
                .find("image 999 (test) is not in the dataset"),
            std::string::npos);
  EXPECT_NE(error_of("{\"mode\": \"iw\", \"seed\": 0, \"train\": [100], \"val\": [], \"test\": [100]}")
                .find("image 100 is in both train and test"),
            std::string::npos);
  EXPECT_NE(error_of("{\"mode\": \"iw\", \"seed\": 0, \"train\": [100], \"val\": [], \"test\": [101]}")
                .find("covers 2 of the 85 images"),
            std::string::npos);
  // Found by fuzz_splits: numbers out of int's range were converted regardless (undefined behaviour).
  EXPECT_NE(error_of("{\"mode\": \"iw\", \"seed\": 0, \"train\": [1e55], \"val\": [], \"test\": []}")
                .find("train: '1e+55' is not an image id"),
            std::string::npos)
      << error_of("{\"mode\": \"iw\", \"seed\": 0, \"train\": [1e55], \"val\": [], \"test\": []}");
  EXPECT_NE(error_of("{\"mode\": \"iw\", \"seed\": 1e300, \"train\": [], \"val\": [], \"test\": []}")
                .find("seed must be a non-negative integer"),
            std::string::npos);
  // Object-wise file that splits object 0 (images 100 and 101) across train and test.
  std::string train;
  for (int id = 101; id <= 184; ++id) train += (id > 101 ? "," : "") + std::to_string(id);
  EXPECT_NE(error_of("{\"mode\": \"ow\", \"seed\": 0, \"train\": [" + train +
                     "], \"val\": [], \"test\": [100]}")
                .find("object 0 is in both"),
            std::string::npos);
}

TEST(Splits, OptionsValidate) {
  SplitOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.test = 0.2;
  EXPECT_EQ(o.Validate(), "data.train_fraction + data.val_fraction + data.test_fraction must sum to 1");
  o.test = -0.1;
  EXPECT_EQ(o.Validate(), "data.test_fraction must be in [0, 1]");
  o = {};
  o.train = 0;
  o.test = 0.99;
  EXPECT_EQ(o.Validate(), "data.train_fraction must be > 0");
  EXPECT_THROW(MakeSplits(Sample(), o), OptionError);
}

TEST(Splits, ObjectWiseNeedsAnObjectMap) {
  CornellDataset ds = Sample();
  ds.object_map_path.clear();
  for (auto& im : ds.images) im.object_id = -1;
  SplitOptions o;
  o.mode = SplitMode::kObjectWise;
  EXPECT_THROW(MakeSplits(ds, o), DataError);
}

TEST(Folds, ObjectWiseFoldsPartitionTheImagesAndKeepObjectsWhole) {
  for (int k : {2, 5, 23}) {
    const Folds f = MakeFolds(Sample(), SplitMode::kObjectWise, k, 7);
    ASSERT_EQ(f.size(), k);
    std::set<int> images;
    std::map<int, int> fold_of_object;
    size_t smallest = 1000, largest = 0;
    for (int i = 0; i < k; ++i) {
      const auto objects = ObjectsOf(f.images[i]);
      smallest = std::min(smallest, objects.size());
      largest = std::max(largest, objects.size());
      for (int id : f.images[i]) EXPECT_TRUE(images.insert(id).second) << "image " << id << " in two folds";
      for (int obj : objects)
        EXPECT_TRUE(fold_of_object.emplace(obj, i).second) << "object " << obj << " in two folds";
    }
    EXPECT_EQ(images.size(), 85u);
    EXPECT_EQ(fold_of_object.size(), 23u);
    EXPECT_LE(largest - smallest, 1u);  // 23 objects dealt round-robin
  }
  // Reproducible from the seed, different under another.
  EXPECT_EQ(MakeFolds(Sample(), SplitMode::kObjectWise, 5, 7).images,
            MakeFolds(Sample(), SplitMode::kObjectWise, 5, 7).images);
  EXPECT_NE(MakeFolds(Sample(), SplitMode::kObjectWise, 5, 8).images,
            MakeFolds(Sample(), SplitMode::kObjectWise, 5, 7).images);
  // Image-wise: 85 images into 5 folds of 17.
  const Folds iw = MakeFolds(Sample(), SplitMode::kImageWise, 5, 7);
  for (const auto& fold : iw.images) EXPECT_EQ(fold.size(), 17u);
}

TEST(Folds, FoldSplitsTestTheFoldAndCarveValidationFromTheOthers) {
  const Folds f = MakeFolds(Sample(), SplitMode::kObjectWise, 5, 3);
  for (int k = 0; k < 5; ++k) {
    const Splits s = FoldSplits(Sample(), f, k, 0.05);
    ExpectPartition(s, 85);
    EXPECT_EQ(s.test, f.images[k]);
    const auto tr = ObjectsOf(s.train), va = ObjectsOf(s.val), te = ObjectsOf(s.test);
    EXPECT_EQ(va.size(), 1u);  // round(0.05 * 23)
    for (int obj : va) EXPECT_FALSE(tr.count(obj) || te.count(obj));
    for (int obj : te) EXPECT_FALSE(tr.count(obj));
  }
  EXPECT_TRUE(FoldSplits(Sample(), f, 0, 0.0).val.empty());
  EXPECT_THROW(FoldSplits(Sample(), f, 5, 0.05), OptionError);
}

TEST(Folds, ClearErrorsBeforeAnyTraining) {
  auto error_of = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of([] { MakeFolds(Sample(), SplitMode::kObjectWise, 24, 0); })
                .find("--folds 24 is more than the 23 objects"),
            std::string::npos);
  EXPECT_NE(error_of([] { MakeFolds(Sample(), SplitMode::kImageWise, 1, 0); }).find("--folds must be >= 2"),
            std::string::npos);
  CornellDataset no_map = Sample();
  for (auto& im : no_map.images) im.object_id = -1;
  EXPECT_NE(error_of([&] { MakeFolds(no_map, SplitMode::kObjectWise, 5, 0); }).find("need z.txt"), std::string::npos);
  CornellDataset unlabelled = Sample();
  unlabelled.images[3].positives.clear();
  EXPECT_NE(error_of([&] { MakeFolds(unlabelled, SplitMode::kObjectWise, 5, 0); }).find("no positive rectangle"),
            std::string::npos);
}

TEST(Folds, FileRoundTripAndValidation) {
  test::TempDir t;
  const Folds f = MakeFolds(Sample(), SplitMode::kObjectWise, 4, 9);
  WriteFolds(f, t / "folds.json");
  const Folds r = ReadFolds(t / "folds.json", Sample());
  EXPECT_EQ(r.mode, SplitMode::kObjectWise);
  EXPECT_EQ(r.seed, 9u);
  EXPECT_EQ(r.images, f.images);
  auto error_of = [&](const std::string& content) {
    t.Write("bad.json", content);
    try {
      ReadFolds(t / "bad.json", Sample());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("{\"mode\": \"ow\"}").find("not a folds file"), std::string::npos);
  // Object 0 is images 100 and 101: apart, they break an object-wise fold file.
  std::string rest;
  for (int id = 102; id <= 184; ++id) rest += "," + std::to_string(id);
  EXPECT_NE(error_of("{\"mode\": \"ow\", \"seed\": 0, \"folds\": [[100], [101" + rest + "]]}")
                .find("object 0 is in both fold 0 and fold 1"),
            std::string::npos);
  EXPECT_NE(error_of("{\"mode\": \"iw\", \"seed\": 0, \"folds\": [[100], [101]]}").find("covers 2 of the 85"),
            std::string::npos);
}

}  // namespace
}  // namespace graspvs
