#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/image_io.h"

#include <chrono>
#include <opencv2/imgcodecs.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"

namespace graspvs {

ImageCache::ImageCache(const CornellDataset& ds) {
  images_.reserve(ds.images.size());
  for (const auto& im : ds.images) {
    images_.push_back(ReadImage(im.image_path));
  }
}

void ImageToInput(const cv::Mat& bgr, float* out) {
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* row = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, row += 3, out += 3) {
      out[0] = row[2] / 127.5f - 1.f;
      out[1] = row[1] / 127.5f - 1.f;
      out[2] = row[0] / 127.5f - 1.f;
    }
  }
}

void FillGraspBatch(const CornellDataset& ds, const ImageCache& cache,
                    const std::vector<CropInstance>& index, const std::vector<int64_t>& order,
                    int64_t batch_index, int batch_size, const GraspSampling& g, GraspBatch* b) {
  const int64_t begin = batch_index * batch_size;
  const int64_t end = std::min<int64_t>(begin + batch_size, order.size());
  const int side = g.crop.out_size;
  GraspTargetCodec codec = g.codec;
  codec.size = side;
  const int d = codec.Dims();
  b->index = batch_index;
  b->size = static_cast<int>(end - begin);
  b->side = side;
  b->dims = d;
  b->images.resize(static_cast<size_t>(b->size) * side * side * 3);
  b->targets.resize(static_cast<size_t>(b->size) * d);
  b->instances.assign(order.begin() + begin, order.begin() + end);
  b->max_targets = 0;
  if (g.all_targets)
    for (int i = 0; i < b->size; ++i)
      b->max_targets = std::max<int>(b->max_targets, ds.images[index[b->instances[i]].image].positives.size());
  b->all_targets.assign(static_cast<size_t>(b->size) * b->max_targets * d, 0.f);
  const uint64_t epoch_seed = Rng::Derive(g.crop.seed ^ 0xA5A5A5A5ull, static_cast<uint64_t>(g.epoch));
  std::vector<Corners> labels;
  for (int i = 0; i < b->size; ++i) {
    const CropInstance& in = index[b->instances[i]];
    const cv::Mat patch = AugmentedCrop(cache.Get(in.image), ds.images[in.image], in, g.crop, g.augment,
                                        Rng::Derive(epoch_seed, static_cast<uint64_t>(b->instances[i])), &labels);
    ImageToInput(patch, b->images.data() + static_cast<size_t>(i) * side * side * 3);
    const auto t = codec.Encode(FromCorners(labels[in.target]));
    std::copy(t.begin(), t.begin() + d, b->targets.begin() + static_cast<size_t>(i) * d);
    for (int j = 0; j < b->max_targets; ++j) {
      const auto tj = codec.Encode(FromCorners(labels[j < static_cast<int>(labels.size()) ? j : 0]));
      std::copy(tj.begin(), tj.begin() + d,
                b->all_targets.begin() + (static_cast<size_t>(i) * b->max_targets + j) * d);
    }
  }
}

GraspBatchPrefetcher::GraspBatchPrefetcher(const CornellDataset& ds, const ImageCache& cache,
                                           const std::vector<CropInstance>& index,
                                           std::vector<int64_t> order, int batch_size,
                                           const GraspSampling& sampling, int workers,
                                           int64_t first_batch)
    : ds_(ds), cache_(cache), index_(index), order_(std::move(order)), batch_size_(batch_size),
      sampling_(sampling) {
  num_batches_ = (static_cast<int64_t>(order_.size()) + batch_size - 1) / batch_size;
  next_to_make_ = next_to_give_ = first_batch;
  capacity_ = 2 * workers;
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { Work(); });
}

GraspBatchPrefetcher::~GraspBatchPrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void GraspBatchPrefetcher::Work() {
  while (true) {
    int64_t mine;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] {
        return stop_ || next_to_make_ >= num_batches_ || next_to_make_ < next_to_give_ + capacity_;
      });
      if (stop_ || next_to_make_ >= num_batches_) return;
      mine = next_to_make_++;
    }
    GraspBatch b;
    try {
      FillGraspBatch(ds_, cache_, index_, order_, mine, batch_size_, sampling_, &b);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      error_ = std::current_exception();
      stop_ = true;
      cv_.notify_all();
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      ready_.emplace(mine, std::move(b));
    }
    cv_.notify_all();
  }
}

int64_t GraspBatchPrefetcher::NextToStart() {
  std::lock_guard<std::mutex> lock(mu_);
  return next_to_make_;
}

bool GraspBatchPrefetcher::Next(GraspBatch* out) {
  std::unique_lock<std::mutex> lock(mu_);
  if (next_to_give_ >= num_batches_) return false;
  const auto t0 = std::chrono::steady_clock::now();
  cv_.wait(lock, [&] { return error_ || ready_.count(next_to_give_) > 0; });
  last_wait_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (error_) std::rethrow_exception(error_);
  auto it = ready_.find(next_to_give_);
  *out = std::move(it->second);
  ready_.erase(it);
  ++next_to_give_;
  lock.unlock();
  cv_.notify_all();
  return true;
}

}  // namespace graspvs
