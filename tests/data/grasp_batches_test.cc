#include "graspvs/data/grasp_batches.h"

#include <gtest/gtest.h>

#include <chrono>
#include <numeric>
#include <thread>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "test_util.h"

namespace graspvs {
namespace {

const CornellDataset& Sample() {
  static const CornellDataset ds = LoadCornell(test::SampleDir());
  return ds;
}
const ImageCache& SampleCache() {
  static const ImageCache cache(Sample());
  return cache;
}

struct Fixture {
  const CornellDataset& ds = Sample();
  const ImageCache& cache = SampleCache();
  GraspSampling sampling;
  std::vector<CropInstance> index;
  std::vector<int64_t> order;
  Fixture() {
    sampling.crop.stride = 60;  // a few instances per image: a small epoch
    index = BuildCropIndex(ds, {0, 1, 2, 3}, sampling.crop);
    order.resize(index.size());
    std::iota(order.begin(), order.end(), 0);
    Rng(7).Shuffle(order);
  }
};

void ExpectSameBatch(const GraspBatch& a, const GraspBatch& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.size, b.size);
  EXPECT_EQ(a.instances, b.instances);
  EXPECT_EQ(a.targets, b.targets);
  EXPECT_TRUE(a.images == b.images) << "batch " << a.index << ": the pixels differ";
}

TEST(ImageToInput, RgbOrderInMinusOneToOne) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {0, 255, 51};  // B G R
  bgr.at<cv::Vec3b>(0, 1) = {255, 0, 0};
  float out[6];
  ImageToInput(bgr, out);
  EXPECT_FLOAT_EQ(out[0], 51 / 127.5f - 1);  // R first
  EXPECT_FLOAT_EQ(out[1], 1);
  EXPECT_FLOAT_EQ(out[2], -1);
  EXPECT_FLOAT_EQ(out[3], -1);
  EXPECT_FLOAT_EQ(out[5], 1);
}

TEST(GraspBatchPrefetcher, GivesEveryBatchInOrderAsFillCutsIt) {
  const Fixture f;
  const int batch = 7;
  const int64_t n = (static_cast<int64_t>(f.order.size()) + batch - 1) / batch;
  ASSERT_GE(n, 4);
  for (int workers : {1, 3}) {
    GraspBatchPrefetcher p(f.ds, f.cache, f.index, f.order, batch, f.sampling, workers);
    EXPECT_EQ(p.NumBatches(), n);
    GraspBatch got, want;
    for (int64_t k = 0; k < n; ++k) {
      ASSERT_TRUE(p.Next(&got)) << "batch " << k;
      FillGraspBatch(f.ds, f.cache, f.index, f.order, k, batch, f.sampling, &want);
      ExpectSameBatch(got, want);
    }
    EXPECT_EQ(got.size, static_cast<int>(f.order.size() - (n - 1) * batch));  // the short last one
    EXPECT_FALSE(p.Next(&got));
    EXPECT_FALSE(p.Next(&got));  // and stays over
  }
}

TEST(GraspBatchPrefetcher, StartsAtTheResumedBatch) {
  const Fixture f;
  GraspBatchPrefetcher p(f.ds, f.cache, f.index, f.order, 5, f.sampling, 2, /*first_batch=*/3);
  GraspBatch got, want;
  ASSERT_TRUE(p.Next(&got));
  FillGraspBatch(f.ds, f.cache, f.index, f.order, 3, 5, f.sampling, &want);
  ExpectSameBatch(got, want);
}

TEST(GraspBatchPrefetcher, StaysAtMostTwoBatchesPerWorkerAhead) {
  const Fixture f;
  GraspBatchPrefetcher p(f.ds, f.cache, f.index, f.order, 1, f.sampling, /*workers=*/1);
  ASSERT_GT(p.NumBatches(), 6);
  // Without a consumer the worker makes two batches and waits: never a third.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(p.NextToStart(), 2);
  GraspBatch b;
  ASSERT_TRUE(p.Next(&b));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(p.NextToStart(), 3);
}

TEST(GraspBatchPrefetcher, AWorkersErrorReachesTheConsumer) {
  Fixture f;
  // An instance whose window lies outside its image: cutting it throws.
  f.index[f.order[9]].ox = 100000;
  GraspBatchPrefetcher p(f.ds, f.cache, f.index, f.order, 4, f.sampling, 2);
  GraspBatch b;
  bool thrown = false;
  try {
    for (int k = 0; k < p.NumBatches(); ++k) p.Next(&b);
  } catch (const Error& e) {
    thrown = true;
    EXPECT_NE(std::string(e.what()).find("outside the image"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(thrown) << "the worker's error was swallowed";
  // Batches before the bad one (batch 2) may have been given; none after it.
  EXPECT_LT(b.index, 2);
}

}  // namespace
}  // namespace graspvs
