#include "graspvs/train/hooks.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/common/progress.h"
#include "graspvs/viz/overlay.h"
#include "graspvs/viz/plot.h"
#include "graspvs/train/checkpoint.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {

double Lr(Trainer& t) { return t.optimizer().param_groups().at(0).options().get_lr(); }

class CheckpointHook : public Hook {
 public:
  CheckpointHook(std::string dir, std::string config, int64_t every, bool keep_last)
      : dir_(std::move(dir)), config_(std::move(config)), every_(every), keep_last_(keep_last) {}

  void AfterStep(Trainer& t) override {
    if (every_ > 0 && t.state().step % every_ == 0) Save(t, "last.pt");
  }
  void AfterEpoch(Trainer& t) override {
    TrainState& s = t.state();
    // No score: no validation split, so nothing to choose by (best.pt once held epoch 1 then).
    const bool scored = HasValidationScore(s.val);
    const double score = scored ? s.val["score"].get<double>() : 0.0;
    const bool improved = scored && score > s.best_score;
    if (improved) s.best_score = score;
    Save(t, "last.pt");
    // The same state as last.pt: copy its bytes rather than serialise the model again.
    if (improved || keep_last_ || !scored)
      WriteAtomically(Path("best.pt"), [&](const std::string& tmp) {
        fs::copy_file(Path("last.pt"), tmp, fs::copy_options::overwrite_existing);
      });
  }
  void AfterTrain(Trainer& t) override {
    if (t.state().stopped_early) Save(t, "last.pt");
    if (!fs::exists(Path("best.pt"))) Save(t, "best.pt");
  }

 private:
  std::string Path(const std::string& name) const { return dir_ + "/checkpoints/" + name; }
  void Save(Trainer& t, const std::string& name) {
    SaveCheckpoint(Path(name), *t.task().model(), t.optimizer(), t.state(), config_);
  }
  std::string dir_, config_;
  int64_t every_;
  bool keep_last_;
};

class MetricsHook : public Hook {
 public:
  explicit MetricsHook(const std::string& dir) : path_(dir + "/metrics.jsonl") {}

  void BeforeTrain(Trainer& t) override {
    const TrainState& s = t.state();
    std::vector<std::string> keep;
    if (s.step > 0 && fs::exists(path_)) {  // resume: drop what the checkpoint does not cover
      std::ifstream in(path_);
      for (std::string line; std::getline(in, line);) {
        if (line.empty()) continue;
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded()) continue;  // a line cut by the kill
        if (j.value("step", 0L) <= s.step) keep.push_back(line);
      }
    }
    out_.open(path_, std::ios::trunc);
    if (!out_) throw Error("cannot write " + path_);
    for (const auto& l : keep) out_ << l << '\n';
    out_.flush();
  }
  void AfterStep(Trainer& t) override {
    const TrainState& s = t.state();
    nlohmann::json j = {{"kind", "step"},        {"step", s.step},
                        {"epoch", s.epoch},      {"loss", s.loss},
                        {"lr", Lr(t)},           {"batch_size", s.batch_size},
                        {"seconds", s.step_seconds}, {"data_seconds", s.data_seconds}};
    if (s.world_size > 1) j["sync_seconds"] = s.sync_seconds;
    out_ << j.dump() << '\n';
    out_.flush();
  }
  void AfterEpoch(Trainer& t) override {
    const TrainState& s = t.state();
    const nlohmann::json j = {{"kind", "epoch"}, {"epoch", s.epoch}, {"step", s.step},
                              {"train_loss", s.epoch_loss}, {"val", s.val}};
    out_ << j.dump() << '\n';
    out_.flush();
  }

 private:
  std::string path_;
  std::ofstream out_;
};

class PlotHook : public Hook {
 public:
  explicit PlotHook(std::string dir) : dir_(std::move(dir)) {}
  void AfterEpoch(Trainer&) override { Draw(); }
  void AfterTrain(Trainer&) override { Draw(); }

 private:
  void Draw() {
    Series train{"train loss (step)", {}, {}, {200, 120, 40}};
    Series smooth{"train loss (avg of 20)", {}, {}, {120, 40, 0}};
    Series val{"val loss (epoch)", {}, {}, {0, 0, 220}, true};
    std::ifstream in(dir_ + "/metrics.jsonl");
    double ema = NAN;
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded()) continue;
      const double step = j.value("step", 0.0);
      if (j.value("kind", "") == "step") {
        const double l = j.value("loss", NAN);
        train.x.push_back(step);
        train.y.push_back(l);
        ema = std::isnan(ema) ? l : ema + (l - ema) / 20;
        smooth.x.push_back(step);
        smooth.y.push_back(ema);
      } else if (j.contains("val") && j["val"].contains("val_loss") && j["val"]["val_loss"].is_number()) {
        val.x.push_back(step);
        val.y.push_back(j["val"]["val_loss"].get<double>());
      }
    }
    PlotOptions o;
    o.title = "graspvs training: " + dir_;
    o.x_label = "step";
    o.y_label = "MSE loss";
    o.log_y = true;
    WriteImage(dir_ + "/loss.png", PlotSeries({train, smooth, val}, o));
  }
  std::string dir_;
};

class LrScheduleHook : public Hook {
 public:
  LrScheduleHook(double lr, std::string schedule) : lr_(lr), schedule_(std::move(schedule)) {}
  void BeforeTrain(Trainer& t) override { Set(t); }
  void AfterStep(Trainer& t) override { Set(t); }

 private:
  void Set(Trainer& t) {
    if (schedule_ == "constant") return;  // the optimiser's own (and the checkpoint's) rate
    const TrainState& s = t.state();
    // The epochs' schedule; train.max_steps only stops it early (so a stop-and-resume matches).
    const int64_t total = s.epochs * s.batches_per_epoch;
    const double f = std::min(1.0, static_cast<double>(s.step) / std::max<int64_t>(total, 1));
    const double lr = lr_ * 0.5 * (1 + std::cos(M_PI * f));
    for (auto& g : t.optimizer().param_groups()) g.options().set_lr(lr);
  }
  double lr_;
  std::string schedule_;
};


class ProgressHook : public Hook {
 public:
  explicit ProgressHook(int every) : every_(every), tty_(isatty(STDERR_FILENO)) {}

  void BeforeTrain(Trainer& t) override {
    const TrainState& s = t.state();
    total_ = s.epochs * s.batches_per_epoch;
    if (s.max_steps > 0) total_ = std::min(total_, s.max_steps);
    spdlog::info("training: {} epochs x {} batches = {} steps{}", s.epochs, s.batches_per_epoch,
                 total_, s.step > 0 ? " (resuming at step " + std::to_string(s.step) + ")" : "");
  }
  void AfterStep(Trainer& t) override {
    const TrainState& s = t.state();
    const double rate = s.batch_size / std::max(s.step_seconds, 1e-9);
    rate_ = rate_ <= 0 ? rate : rate_ + (rate - rate_) * 0.1;  // images/s, smoothed
    step_s_ = step_s_ <= 0 ? s.step_seconds : step_s_ + (s.step_seconds - step_s_) * 0.1;
    loss_ = std::isnan(loss_) ? s.loss : loss_ + (s.loss - loss_) * 0.1;
    const double eta = (total_ - s.step) * step_s_;
    char line[256];
    std::snprintf(line, sizeof line, "epoch %d/%d step %ld/%ld loss %.4g  %.1f img/s  ETA %s",
                  s.epoch + 1, s.epochs, static_cast<long>(s.step), static_cast<long>(total_),
                  loss_, rate_, FormatDuration(eta).c_str());
    if (tty_) {
      const int width = 24;
      const int filled = static_cast<int>(width * s.step / std::max<int64_t>(total_, 1));
      std::fprintf(stderr, "\r[%s%s] %s\033[K", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), line);
      std::fflush(stderr);
    } else if (s.step % every_ == 0 || s.step == total_) {
      spdlog::info("{}", line);
    }
  }
  void AfterEpoch(Trainer& t) override {
    if (tty_) std::fprintf(stderr, "\n");
    const TrainState& s = t.state();
    spdlog::info("epoch {} done: train loss {:.4g}, val {}", s.epoch, s.epoch_loss, s.val.dump());
  }
  void AfterTrain(Trainer& t) override {
    if (tty_ && t.state().stopped_early) std::fprintf(stderr, "\n");
  }

 private:
  int every_;
  bool tty_;
  int64_t total_ = 0;
  double rate_ = 0, step_s_ = 0, loss_ = NAN;
};

}  // namespace

std::unique_ptr<Hook> MakeCheckpointHook(const std::string& run_dir, const std::string& config,
                                         int64_t every, const std::string& select) {
  return std::make_unique<CheckpointHook>(run_dir, config, every, select == "last");
}
std::unique_ptr<Hook> MakeMetricsHook(const std::string& run_dir) {
  return std::make_unique<MetricsHook>(run_dir);
}
std::unique_ptr<Hook> MakePlotHook(const std::string& run_dir) {
  return std::make_unique<PlotHook>(run_dir);
}
std::unique_ptr<Hook> MakeLrScheduleHook(double lr, const std::string& schedule) {
  return std::make_unique<LrScheduleHook>(lr, schedule);
}
std::unique_ptr<Hook> MakeProgressHook(int every) { return std::make_unique<ProgressHook>(every); }

}  // namespace graspvs
