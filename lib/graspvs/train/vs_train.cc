#include "graspvs/train/vs_train.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <numeric>
#include <optional>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "graspvs/data/vs_batches.h"
#include "graspvs/eval/vs_eval.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/models/vs_nets.h"
#include "graspvs/models/tensor_io.h"
#include "graspvs/train/data_parallel.h"
#include "graspvs/train/run.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/train/vs_loss.h"

namespace graspvs {

namespace {

class VsTask : public TrainTask {
 public:
  VsTask(const VsTrainConfig& cfg, const VsData& data, const VsViewCache& cache, DataParallel* dp,
         const torch::Device& device)
      : cfg_(cfg),
        data_(data),
        cache_(cache),
        share_(dp, cfg.train.batch_size, cfg.seed, cfg.train.precision, device) {
    model_ = VsModels().Build(cfg.model_name, cfg.model);
    model_->to(share_.device());  // before the optimiser sees its parameters
    if (data.splits.train.empty()) throw DataError(data.ds.root + ": the train split has no pair");
  }

  std::shared_ptr<torch::nn::Module> model() override { return model_; }
  int64_t BatchesPerEpoch() const override {
    return (static_cast<int64_t>(data_.splits.train.size()) + cfg_.train.batch_size - 1) / cfg_.train.batch_size;
  }
  void BeginEpoch(int epoch, int64_t first_batch) override {
    std::vector<int64_t> order(data_.splits.train.size());
    std::iota(order.begin(), order.end(), 0);
    Rng rng(cfg_.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(epoch) + 1);
    rng.Shuffle(order);  // a function of (seed, epoch) only: resume sees the same order
    share_.BeginEpoch(order, epoch);  // this rank's part of every global batch (all of it alone)
    // The augmentation's own stream (the XOR keeps it apart from the order's and the weights'
    // streams of the same seed): a function of (seed, epoch), so resume redraws the same.
    augment_ = {cfg_.augment, Rng::Derive(cfg_.seed ^ 0xA5A5A5A5ull, static_cast<uint64_t>(epoch))};
    next_batch_ = first_batch;
  }
  bool NextLoss(torch::Tensor* loss, int* batch_size) override {
    const ShardPlan& plan = share_.plan();
    if (next_batch_ >= plan.NumBatches()) return false;
    const int64_t b = next_batch_++;
    const int64_t begin = b * plan.local_batch;
    const int64_t end = std::min<int64_t>(begin + plan.local_batch, plan.order.size());
    const auto t0 = std::chrono::steady_clock::now();
    FillVsBatch(data_.ds, cache_, data_.splits.train, plan.order, begin, end, cfg_.scale, &batch_, &augment_);
    wait_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const torch::Device& dev = share_.device();  // the CPU: no copy
    const torch::Tensor d = InputTensor(batch_.desired.data(), batch_.size, batch_.height, batch_.width).to(dev);
    const torch::Tensor c = InputTensor(batch_.current.data(), batch_.size, batch_.height, batch_.width).to(dev);
    const torch::Tensor y = torch::from_blob(batch_.targets.data(), {batch_.size, 6}).to(dev);
    const std::vector<int64_t> pairs(plan.order.begin() + begin, plan.order.begin() + end);
    const torch::Tensor pred = share_.Forward(b, pairs, [&] { return model_->forward(d, c); });
    *batch_size = plan.global.at(b);
    *loss = share_.Loss(b, pred, [&](int64_t counted) {
      return VsLoss(pred.narrow(0, 0, counted), y.narrow(0, 0, counted), cfg_.loss, cfg_.loss_floor);
    });
    return true;
  }
  // Filling a batch is a copy and a few poses: done inline, and reported as the data wait.
  double LastDataWaitSeconds() const override { return wait_; }
  nlohmann::json Validate() override {
    if (data_.splits.val.empty()) return {{"val_loss", nullptr}};  // no score: best.pt follows the last epoch
    // The module as it is (eval mode), its outputs in SI units as any VsPredictor's.
    const VsForward forward = [this](const VsBatch& b) {
      torch::InferenceMode guard;
      const torch::Device& dev = share_.device();
      return VelocitiesFromOutput(model_
                                      ->forward(InputTensor(b.desired.data(), b.size, b.height, b.width).to(dev),
                                                InputTensor(b.current.data(), b.size, b.height, b.width).to(dev))
                                      .to(torch::kCPU),
                                  cfg_.scale);
    };
    const VsScore s = ScoreVsPairs(forward, data_.ds, cache_, data_.splits.val, cfg_.scale, cfg_.val_max_pairs);
    return {{"val_loss", s.mse()}, {"val_pairs", s.n}, {"score", -s.mse()}};
  }

 private:
  const VsTrainConfig& cfg_;
  const VsData& data_;
  const VsViewCache& cache_;
  std::shared_ptr<VsNetImpl> model_;
  RankShare share_;  // this process's part of each batch (all of it alone)
  int64_t next_batch_ = 0;
  VsPairAugment augment_;  // this epoch's draws (augment.*; off: the pairs as rendered)
  VsBatch batch_;
  double wait_ = 0;
};

// `v` is `cfg` read once by the caller (a bad config fails before anything is written).
// With `dp`, a rank of a data-parallel world: rank 0 alone writes the run folder.
nlohmann::json Run(const Config& cfg, const VsTrainConfig& v, const std::string& run_dir, bool resume,
                   DataParallel* dp, const torch::Device& device) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool writer = WritesRunFolder(dp);
  std::optional<LogFile> log;
  if (writer) log.emplace(run_dir + "/train.log");
  spdlog::info("{} {} (config {}, model {})", resume ? "resuming" : "training", run_dir,
               cfg.source().empty() ? "defaults" : cfg.source(), v.model_name);
  const VsData data = LoadVsData(cfg);
  if (resume) {
    CheckVsSplitSummary(data, run_dir + "/splits.json");
  } else if (writer) {
    cfg.Write(run_dir + "/config.yaml");
    WriteVsSplitSummary(data, run_dir + "/splits.json");
  }
  spdlog::info("{}: {} scenes, {} views, {} pairs; {} split: train {}, val {}, test {}", data.ds.root,
               data.ds.scenes.size(), data.ds.NumViews(), data.pairs.size(), ToString(v.split.mode),
               data.splits.train.size(), data.splits.val.size(), data.splits.test.size());
  const auto tc = std::chrono::steady_clock::now();
  const VsViewCache cache(data.ds, v.model.width, v.model.height);
  spdlog::info("views decoded at {}x{} in {:.1f} s", v.model.width, v.model.height,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count());

  torch::manual_seed(v.seed);  // weights; dropout draws from the same generator
  VsTask task(v, data, cache, dp, device);
  auto optimizer = MakeOptimizer(v.optim, *task.model());
  const TrainState s = RunTrainer(task, *optimizer, v.optim, v.train, cfg, run_dir, resume, dp, device);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("done: {} steps in {:.0f} s; checkpoints in {}/checkpoints", s.step, seconds, run_dir);
  return {{"run", run_dir},     {"steps", s.step}, {"epochs_done", s.epoch},
          {"seconds", seconds}, {"val", s.val},    {"model_parameters", CountTrainable(*task.model())}};
}

}  // namespace

nlohmann::json TrainVs(const Config& cfg, const std::string& run_dir) {
  const VsTrainConfig v = ReadVsTrainConfig(cfg);
  return RunInWorld(cfg, v.train, run_dir, false, NewRun, [&](DataParallel* dp, const torch::Device& device) { return Run(cfg, v, run_dir, false, dp, device); });
}

nlohmann::json ResumeVs(const std::string& run_dir, const std::vector<std::string>& overrides) {
  const Config cfg = ResumableConfig(run_dir, overrides);
  const VsTrainConfig v = ReadVsTrainConfig(cfg);
  return RunInWorld(cfg, v.train, run_dir, true, LockedRun, [&](DataParallel* dp, const torch::Device& device) { return Run(cfg, v, run_dir, true, dp, device); });
}

}  // namespace graspvs
