#include "graspvs/data/vs_batches.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/image_io.h"

namespace graspvs {

VsViewCache::VsViewCache(const VsDataset& ds, int width, int height, int threads)
    : width_(width), height_(height) {
  std::vector<std::pair<int, int>> jobs;
  views_.resize(ds.scenes.size());
  for (size_t s = 0; s < ds.scenes.size(); ++s) {
    views_[s].resize(ds.scenes[s].views.size());
    for (size_t v = 0; v < ds.scenes[s].views.size(); ++v) jobs.emplace_back(s, v);
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex mu;
  auto work = [&] {
    for (size_t j; (j = next++) < jobs.size();) {
      const auto [s, v] = jobs[j];
      const std::string path = ds.scenes[s].ImagePath(v);
      cv::Mat img;
      try {
        img = ReadImage(path);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        return;
      }
      if (img.cols == width && img.rows == height)
        views_[s][v] = img;
      else
        cv::resize(img, views_[s][v], cv::Size(width, height), 0, 0, cv::INTER_AREA);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

std::array<double, 6> PairLabel(const VsDataset& ds, const VsPair& p) {
  const VsScene& s = ds.scenes.at(p.scene);
  const Twist v = VelocityLabel(RelativePose(PoseToMatrix(s.views.at(p.desired).pose),
                                             PoseToMatrix(s.views.at(p.current).pose)));
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

std::array<double, 6> MirrorLabel(std::array<double, 6> v, bool lr, bool ud) {
  if (lr) v = {-v[0], v[1], v[2], v[3], -v[4], -v[5]};
  if (ud) v = {v[0], -v[1], v[2], -v[3], v[4], -v[5]};
  return v;
}

void FillVsBatch(const VsDataset& ds, const VsViewCache& cache, const std::vector<VsPair>& pairs,
                 const std::vector<int64_t>& order, int64_t begin, int64_t end,
                 const std::array<double, 2>& scale, VsBatch* b, const VsPairAugment* augment) {
  const bool augmented = augment && augment->options.Enabled();
  b->size = static_cast<int>(end - begin);
  b->width = cache.width();
  b->height = cache.height();
  const size_t per = static_cast<size_t>(b->width) * b->height * 3;
  b->desired.resize(per * b->size);
  b->current.resize(per * b->size);
  b->targets.resize(6 * static_cast<size_t>(b->size));
  for (int i = 0; i < b->size; ++i) {
    const int64_t k = order.at(begin + i);
    const VsPair& p = pairs.at(k);
    auto v = PairLabel(ds, p);
    if (!augmented) {
      ImageToInput(cache.Get(p.scene, p.desired), b->desired.data() + per * i);
      ImageToInput(cache.Get(p.scene, p.current), b->current.data() + per * i);
    } else {
      const AugmentOptions& a = augment->options;
      Rng rng(Rng::Derive(augment->seed, static_cast<uint64_t>(k)));
      const bool lr = a.flip && rng.Uniform(2) == 1, ud = a.flip && rng.Uniform(2) == 1;
      cv::Mat d = cache.Get(p.scene, p.desired).clone(), c = cache.Get(p.scene, p.current).clone();
      if (lr || ud) {
        const int code = lr && ud ? -1 : lr ? 1 : 0;  // cv::flip: 1 about the y axis, 0 about x
        cv::flip(d, d, code);
        cv::flip(c, c, code);
        v = MirrorLabel(v, lr, ud);
      }
      if (a.Photometric()) {
        const PhotometricDraw draw = DrawPhotometric(a, rng);
        const double mean = GreyMean(d);
        ApplyPhotometric(draw, mean, &d);
        ApplyPhotometric(draw, mean, &c);
      }
      ImageToInput(d, b->desired.data() + per * i);
      ImageToInput(c, b->current.data() + per * i);
    }
    for (int a = 0; a < 6; ++a) b->targets[6 * i + a] = static_cast<float>(v[a] * scale[a < 3 ? 0 : 1]);
  }
}

}  // namespace graspvs
