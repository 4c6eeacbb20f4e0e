// Training and evaluation batches of sliding crops, cut on demand from decoded images by worker
// threads, in parallel with the optimiser. No LibTorch: a batch is plain float buffers laid out
// NHWC, which the torch side wraps without a copy as a channels-last NCHW tensor.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>
#include <vector>

#include "graspvs/data/augment.h"
#include "graspvs/data/cornell.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/grasp_codec.h"

namespace graspvs {

// Every image of the dataset decoded once (BGR, 8-bit): 0.9 MB per 640x480 image.
class ImageCache {
 public:
  explicit ImageCache(const CornellDataset& ds);
  const cv::Mat& Get(int image_index) const { return images_.at(image_index); }

 private:
  std::vector<cv::Mat> images_;
};

// Network input normalisation: RGB order, value / 127.5 - 1, so pixels are in [-1, 1].
void ImageToInput(const cv::Mat& bgr224, float* out_hwc);

// How a batch's instances become inputs and targets.
struct GraspSampling {
  CropOptions crop;
  AugmentOptions augment;   // none for evaluation
  GraspTargetCodec codec;
  int epoch = 0;            // seeds the augmentation draws, with crop.seed and the instance
  bool all_targets = false; // also fill GraspBatch::all_targets (train.target: nearest)
};

struct GraspBatch {
  int64_t index = 0;           // batch number within the epoch
  int size = 0;                // instances in this batch
  int side = 0;                // crop side
  int dims = 5;                // codec outputs per rectangle
  std::vector<float> images;   // size * side * side * 3, NHWC, normalised RGB
  std::vector<float> targets;  // size * dims, the codec of each instance's drawn target
  // With all_targets: size * max_targets * dims, every positive of each instance's image,
  // padded by repeating its first (a min over them is unchanged by the padding).
  int max_targets = 0;
  std::vector<float> all_targets;
  std::vector<int64_t> instances;  // indices into the crop index
};

// Cuts batch `index` of `order` (indices into `index`) into `out`.
void FillGraspBatch(const CornellDataset& ds, const ImageCache& cache,
                    const std::vector<CropInstance>& index, const std::vector<int64_t>& order,
                    int64_t batch_index, int batch_size, const GraspSampling& sampling, GraspBatch* out);

// Produces batches first_batch, first_batch + 1, ... of one epoch's `order` on `workers`
// threads, at most 2 * workers ahead of the consumer; Next() returns them in order.
class GraspBatchPrefetcher {
 public:
  GraspBatchPrefetcher(const CornellDataset& ds, const ImageCache& cache,
                       const std::vector<CropInstance>& index, std::vector<int64_t> order,
                       int batch_size, const GraspSampling& sampling, int workers,
                       int64_t first_batch = 0);
  ~GraspBatchPrefetcher();
  int64_t NumBatches() const { return num_batches_; }
  // False when the epoch is over.
  bool Next(GraspBatch* out);
  // How long the last Next() waited for its batch: > 0 means the loader is the bottleneck.
  double LastWaitSeconds() const { return last_wait_; }
  // The batch number the workers will start next: never more than 2 * workers past the batch
  // Next() gives next (the back-pressure that bounds the loader's memory).
  int64_t NextToStart();

 private:
  void Work();

  const CornellDataset& ds_;
  const ImageCache& cache_;
  const std::vector<CropInstance>& index_;
  const std::vector<int64_t> order_;
  const int batch_size_;
  const GraspSampling sampling_;
  int64_t num_batches_ = 0;
  int capacity_ = 2;
  double last_wait_ = 0;

  std::mutex mu_;
  std::condition_variable cv_;
  std::map<int64_t, GraspBatch> ready_;
  int64_t next_to_make_ = 0;
  int64_t next_to_give_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

}  // namespace graspvs
