#include "graspvs/train/grasp_train.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <filesystem>
#include <numeric>
#include <optional>

#include "graspvs/common/rng.h"
#include "graspvs/data/cornell.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/splits.h"
#include "graspvs/data/summary.h"
#include "graspvs/eval/grasp_eval.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/models/tensor_io.h"
#include "graspvs/train/checkpoint.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/train/data_parallel.h"
#include "graspvs/train/launch.h"
#include "graspvs/models/checkpoint.h"
#include "graspvs/common/files.h"
#include "graspvs/train/grasp_loss.h"
#include "graspvs/train/run.h"
#include "graspvs/train/trainer.h"

namespace graspvs {

namespace {

class GraspTask : public TrainTask {
 public:
  GraspTask(const GraspTrainConfig& cfg, const CornellDataset& ds, const ImageCache& cache,
            const Splits& splits, DataParallel* dp, const torch::Device& device)
      : cfg_(cfg),
        ds_(ds),
        cache_(cache),
        share_(dp, cfg.train.batch_size, cfg.seed, cfg.train.precision, device) {
    model_ = GraspModels().Build(cfg.model.name, cfg.model);
    model_->to(share_.device());  // before the optimiser sees its parameters
    weights_ = GraspOutputWeights(cfg.codec.Dims(), cfg.weight_position, cfg.weight_size, cfg.weight_angle);
    rect_loss_ = cfg.loss == "l1" ? RectLoss::kAbsolute : RectLoss::kSquared;
    if (weights_.defined()) weights_ = weights_.to(share_.device());
    train_index_ = BuildCropIndex(ds, ImageIndices(ds, splits.train), cfg.crop);
    val_index_ = BuildCropIndex(ds, ImageIndices(ds, splits.val), cfg.crop);
    if (cfg.target == "central")
      for (CropInstance& in : train_index_) in.target = CentralPositive(ds.images[in.image]);
    if (train_index_.empty()) throw DataError(ds.root + ": the train split has no crop instance");
    spdlog::info("train: {} images, {} instances; val: {} images, {} instances",
                 splits.train.size(), train_index_.size(), splits.val.size(), val_index_.size());
  }

  std::shared_ptr<torch::nn::Module> model() override { return model_.ptr(); }
  GraspNet& net() { return model_; }
  int64_t BatchesPerEpoch() const override {
    return (static_cast<int64_t>(train_index_.size()) + cfg_.train.batch_size - 1) /
           cfg_.train.batch_size;
  }
  void BeginEpoch(int epoch, int64_t first_batch) override {
    std::vector<int64_t> order(train_index_.size());
    std::iota(order.begin(), order.end(), 0);
    Rng rng(cfg_.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(epoch) + 1);
    rng.Shuffle(order);  // a function of (seed, epoch) only: resume sees the same order
    share_.BeginEpoch(order, epoch);  // this rank's part of every global batch (all of it alone)
    prefetch_.reset();
    prefetch_ = std::make_unique<GraspBatchPrefetcher>(ds_, cache_, train_index_, share_.plan().order,
                                                       share_.plan().local_batch, Sampling(epoch),
                                                       cfg_.train.loader_workers, first_batch);
  }
  // How many training crops a second one loader thread cuts (FillGraspBatch on this thread alone,
  // `batches` batches of epoch 0): the loader's share of a step, for `graspvs bench`.
  double LoaderCropsPerSecond(int batches) {
    std::vector<int64_t> order(train_index_.size());
    std::iota(order.begin(), order.end(), 0);
    GraspBatch b;
    int64_t crops = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < batches; ++i) {
      FillGraspBatch(ds_, cache_, train_index_, order, i, cfg_.train.batch_size, Sampling(0), &b);
      crops += b.size;
    }
    return crops / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  bool NextLoss(torch::Tensor* loss, int* batch_size) override {
    if (!prefetch_->Next(&current_)) return false;  // current_ backs the input until next call
    const torch::Tensor x =
        InputTensor(current_.images.data(), current_.size, current_.side, current_.side).to(share_.device());
    const torch::Tensor pred = share_.Forward(current_.index, current_.instances, [&] { return model_->forward(x); });
    *batch_size = share_.plan().global.at(current_.index);
    *loss = share_.Loss(current_.index, pred, [&](int64_t counted) { return CropLoss(pred, counted); });
    return true;
  }
  // The mean loss of the first `counted` crops of the current batch.
  torch::Tensor CropLoss(torch::Tensor pred, int64_t counted) {
    // [B, P, D]: the positives a crop may be trained toward (train.target nearest), else its one target.
    torch::Tensor positives =
        current_.max_targets > 0
            ? torch::from_blob(current_.all_targets.data(), {current_.size, current_.max_targets, current_.dims})
            : torch::from_blob(current_.targets.data(), {current_.size, 1, current_.dims});
    positives = positives.to(share_.device());
    if (counted < current_.size) {
      pred = pred.narrow(0, 0, counted);
      positives = positives.narrow(0, 0, counted);
    }
    if (cfg_.model.hypotheses > 1)  // K rectangles, winner-takes-all or by cell
      return cfg_.hypothesis_assign == "cell"
                 ? HypothesesCellLoss(pred, positives, cfg_.model.hypotheses, cfg_.hypothesis_score_weight, weights_,
                                      cfg_.hypothesis_score_quality, cfg_.model.angle_anchors, cfg_.hypothesis_cover,
                                      rect_loss_)
                 : HypothesesLoss(pred, positives, cfg_.model.hypotheses, cfg_.hypothesis_relax,
                                  cfg_.hypothesis_score_weight, weights_, rect_loss_);
    if (current_.max_targets > 0 || weights_.defined() || rect_loss_ != RectLoss::kSquared)
      // The positive the net is closest to; with one positive, that positive (weighted).
      return NearestTargetLoss(pred, positives, weights_, rect_loss_);
    return torch::mse_loss(pred, positives.squeeze(1));  // the paper's loss
  }
  GraspSampling Sampling(int epoch) const {
    GraspSampling sampling;
    sampling.crop = cfg_.crop;
    sampling.augment = cfg_.augment;
    sampling.codec = cfg_.codec;
    sampling.epoch = epoch;
    sampling.all_targets = cfg_.target == "nearest";
    return sampling;
  }
  double LastDataWaitSeconds() const override { return prefetch_ ? prefetch_->LastWaitSeconds() : 0; }
  nlohmann::json Validate() override {
    if (val_index_.empty()) return {{"val_loss", nullptr}};  // no score: best.pt follows the last epoch
    const int side = cfg_.crop.out_size;
    const GraspForward forward = [this, side](const float* nhwc, int n) {  // the module as it is, eval mode
      torch::InferenceMode guard;
      const torch::Tensor out =
          model_->forward(InputTensor(nhwc, n, side, side).to(share_.device())).to(torch::kCPU).contiguous();
      return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
    };
    const CropScore s = ScoreCrops(forward, cfg_.crop, cfg_.codec, ds_, cache_, val_index_, cfg_.eval.rule);
    // Best checkpoint: highest accuracy; the loss breaks ties.
    return {{"val_loss", s.loss}, {"val_accuracy", s.accuracy}, {"score", s.accuracy - 1e-6 * s.loss}};
  }

 private:
  const GraspTrainConfig& cfg_;
  const CornellDataset& ds_;
  const ImageCache& cache_;
  GraspNet model_{nullptr};
  torch::Tensor weights_;  // train.weight_*; undefined: the plain MSE
  RectLoss rect_loss_ = RectLoss::kSquared;  // train.loss: mse or l1
  std::vector<CropInstance> train_index_, val_index_;
  RankShare share_;  // this process's part of each batch (all of it alone)
  std::unique_ptr<GraspBatchPrefetcher> prefetch_;
  GraspBatch current_;
};

// A new run's splits: data.split_file's (its mode must be data.split's), else made from the config.
Splits NewRunSplits(const Config& cfg, const GraspTrainConfig& g, const CornellDataset& ds) {
  if (g.split_file.empty()) return MakeSplits(ds, g.split);
  Splits splits = ReadSplits(g.split_file, ds);
  if (splits.mode != g.split.mode)
    throw cfg.Invalid("data.split_file", "holds a " + ToString(splits.mode) + " split but data.split is " +
                                             ToString(g.split.mode));
  return splits;
}

// `g` is `cfg` read once by the caller (a bad config fails before anything is written).
// With `dp`, a rank of a data-parallel world: rank 0 alone writes the run folder.
nlohmann::json Run(const Config& cfg, const GraspTrainConfig& g, const std::string& run_dir, bool resume,
                   DataParallel* dp, const torch::Device& device) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool writer = WritesRunFolder(dp);
  const std::string splits_path = run_dir + "/splits.json";
  std::optional<LogFile> log;
  if (writer) log.emplace(run_dir + "/train.log");
  spdlog::info("{} {} (config {})", resume ? "resuming" : "training", run_dir,
               cfg.source().empty() ? "defaults" : cfg.source());

  const CornellDataset ds = LoadCornell(g.data_root);
  Splits splits;
  if (resume) {
    splits = ReadSplits(splits_path, ds);
  } else {
    splits = NewRunSplits(cfg, g, ds);
  }
  if (!resume && writer) {
    cfg.Write(run_dir + "/config.yaml");
    WriteSplits(splits, splits_path);
  }
  const ImageCache cache(ds);

  torch::manual_seed(g.seed);  // weights; dropout draws from the same generator
  GraspTask task(g, ds, cache, splits, dp, device);
  auto optimizer = MakeOptimizer(g.optim, *task.model());
  const TrainState s = RunTrainer(task, *optimizer, g.optim, g.train, cfg, run_dir, resume, dp, device);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("done: {} steps in {:.0f} s; checkpoints in {}/checkpoints", s.step, seconds, run_dir);
  return {{"run", run_dir},     {"steps", s.step},     {"epochs_done", s.epoch},
          {"seconds", seconds}, {"val", s.val},        {"model_parameters", CountTrainable(*task.model())}};
}

}  // namespace

nlohmann::json BenchGraspTraining(const Config& cfg, int warmup, int steps) {
  const GraspTrainConfig g = ReadGraspConfig(cfg);
  const torch::Device device = TrainingDevice(cfg, g.train, false);
  const CornellDataset ds = LoadCornell(g.data_root);
  const Splits splits = MakeSplits(ds, g.split);
  const ImageCache cache(ds);
  torch::manual_seed(g.seed);
  GraspTask task(g, ds, cache, splits, nullptr, device);
  auto optimizer = MakeOptimizer(g.optim, *task.model());
  const double loader_crops_per_s = task.LoaderCropsPerSecond(2);
  task.model()->train();
  task.BeginEpoch(0, 0);
  torch::Tensor loss;
  int batch = 0;
  int64_t images = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < warmup + steps; ++i) {
    if (i == warmup) {
      t0 = std::chrono::steady_clock::now();
      images = 0;
    }
    if (!task.NextLoss(&loss, &batch)) task.BeginEpoch(1, 0), task.NextLoss(&loss, &batch);
    optimizer->zero_grad();
    loss.backward();
    optimizer->step();
    images += batch;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {{"img_per_s", images / s}, {"batch", g.train.batch_size}, {"steps", steps},
          {"seconds", s}, {"loader_workers", g.train.loader_workers},
          {"loader_crops_per_s", loader_crops_per_s}, {"precision", ToString(g.train.precision)}};
}

namespace fs = std::filesystem;

namespace {

// train.ensemble N > 1: the run folder holds N runs, member_<k>/, trained one after the other
// with seeds seed + k on the folder's one splits.json; its ensemble.json names them, which is
// what makes every reader of the folder (GraspPredictor::FromCheckpoint) average them. A resume
// continues the member that was training and trains the rest.
nlohmann::json RunEnsemble(const Config& cfg, const GraspTrainConfig& g, const std::string& run_dir, bool resume) {
  if (WorldEnv::FromEnvironment().distributed())
    throw OptionError("train.ensemble > 1 trains its members one after the other in one process: drop --nproc");
  const std::string index = run_dir + "/ensemble.json", splits_path = run_dir + "/splits.json";
  if (!resume && (fs::exists(index) || fs::exists(run_dir + "/checkpoints/last.pt")))
    throw Error(run_dir + " already holds a run: resume it with --resume " + run_dir + " or choose another --out");
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw Error(run_dir + ": cannot create the run folder: " + ec.message());
  const RunFolderLock lock(run_dir);
  std::vector<std::string> names;
  for (int k = 0; k < g.ensemble; ++k) names.push_back("member_" + std::to_string(k));
  if (resume) {
    const size_t had = EnsembleMembers(run_dir).size();
    if (had != names.size())
      throw OptionError(run_dir + ": an ensemble of " + std::to_string(had) + " models; train.ensemble " +
                        std::to_string(g.ensemble) + " cannot change on resume");
  } else {
    const CornellDataset ds = LoadCornell(g.data_root);
    WriteSplits(NewRunSplits(cfg, g, ds), splits_path);
    cfg.Write(run_dir + "/config.yaml");
    nlohmann::json seeds = nlohmann::json::array();
    for (int k = 0; k < g.ensemble; ++k) seeds.push_back(g.seed + k);
    WriteJsonFile(index, {{"members", names}, {"seeds", seeds}});  // last: it marks the folder an ensemble
  }
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json members = nlohmann::json::array();
  int64_t steps = 0;
  for (int k = 0; k < g.ensemble; ++k) {
    const std::string dir = run_dir + "/" + names[k];
    spdlog::info("ensemble {}: member {}/{} (seed {})", run_dir, k + 1, g.ensemble, g.seed + k);
    const nlohmann::json r =
        fs::exists(dir + "/checkpoints/last.pt")
            ? ResumeGrasp(dir, {})
            : TrainGrasp(cfg.With({"seed=" + std::to_string(g.seed + k), "train.ensemble=1",
                                   "data.split_file=" + splits_path}),
                         dir);
    steps += r.value("steps", int64_t{0});
    members.push_back(r);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {{"run", run_dir}, {"steps", steps}, {"seconds", seconds}, {"members", members}};
}

}  // namespace

nlohmann::json TrainGrasp(const Config& cfg, const std::string& run_dir) {
  const GraspTrainConfig g = ReadGraspConfig(cfg);
  if (g.ensemble > 1) return RunEnsemble(cfg, g, run_dir, false);
  return RunInWorld(cfg, g.train, run_dir, false, NewRun, [&](DataParallel* dp, const torch::Device& device) { return Run(cfg, g, run_dir, false, dp, device); });
}

nlohmann::json ResumeGrasp(const std::string& run_dir, const std::vector<std::string>& overrides) {
  if (!EnsembleMembers(run_dir).empty()) {
    if (!overrides.empty())  // a member's config is the ensemble's plus its seed: one place to change it
      throw OptionError(run_dir + ": an ensemble resumes as it was configured; drop the --set overrides");
    const Config cfg = Config::Load(run_dir + "/config.yaml");
    return RunEnsemble(cfg, ReadGraspConfig(cfg), run_dir, true);
  }
  const Config cfg = ResumableConfig(run_dir, overrides);
  const GraspTrainConfig g = ReadGraspConfig(cfg);
  return RunInWorld(cfg, g.train, run_dir, true, LockedRun, [&](DataParallel* dp, const torch::Device& device) { return Run(cfg, g, run_dir, true, dp, device); });
}

}  // namespace graspvs
