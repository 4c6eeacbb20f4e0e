#include "graspvs/train/run.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <filesystem>

#include "graspvs/common/error.h"
#include "graspvs/optim/nadam.h"
#include "graspvs/train/checkpoint.h"
#include "graspvs/train/hooks.h"

namespace fs = std::filesystem;

namespace graspvs {

LogFile::LogFile(const std::string& path) {
  auto sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path);
  sink->set_pattern("[%Y-%m-%d %H:%M:%S] %l: %v");
  spdlog::default_logger()->sinks().push_back(sink);
  sink_ = sink;
}

LogFile::~LogFile() {
  auto& sinks = spdlog::default_logger()->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(),
                          std::static_pointer_cast<spdlog::sinks::sink>(sink_)),
              sinks.end());
}

std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(const OptimOptions& o, torch::nn::Module& m) {
  if (o.name == "adam")
    return std::make_unique<torch::optim::Adam>(
        m.parameters(), torch::optim::AdamOptions(o.lr).betas({o.beta1, o.beta2}).eps(o.eps));
  return std::make_unique<Nadam>(m.parameters(), NadamOptions(o.lr)
                                                     .beta1(o.beta1)
                                                     .beta2(o.beta2)
                                                     .eps(o.eps)
                                                     .schedule_decay(o.schedule_decay));
}

nlohmann::json NewRun(const std::string& run_dir, const std::function<nlohmann::json()>& body) {
  if (fs::exists(run_dir + "/config.yaml") || fs::exists(run_dir + "/checkpoints"))
    throw Error(run_dir + " already holds a run: resume it with --resume " + run_dir +
                " or choose another --out");
  const bool created = !fs::exists(run_dir);
  fs::create_directories(run_dir + "/checkpoints");
  try {
    return body();
  } catch (...) {
    if (created && !fs::exists(run_dir + "/checkpoints/last.pt")) {
      std::error_code ec;
      fs::remove_all(run_dir, ec);
    }
    throw;
  }
}

Config ResumableConfig(const std::string& run_dir, const std::vector<std::string>& overrides) {
  const std::string config = run_dir + "/config.yaml";
  if (!fs::exists(config)) throw Error(run_dir + ": not a run folder (no config.yaml)");
  if (!fs::exists(run_dir + "/checkpoints/last.pt"))
    throw Error(run_dir + ": no checkpoints/last.pt to resume from");
  return Config::Load(config, overrides);
}

TrainState RunTrainer(TrainTask& task, torch::optim::Optimizer& optimizer, const OptimOptions& o,
                      const TrainOptions& t, const Config& cfg, const std::string& run_dir, bool resume) {
  Trainer trainer(task, optimizer, t.epochs, t.max_steps);
  if (resume) {
    RestoreCheckpoint(run_dir + "/checkpoints/last.pt", *task.model(), optimizer, trainer.state());
    spdlog::info("resumed at epoch {} step {}", trainer.state().epoch, trainer.state().step);
  }
  trainer.AddHook(MakeMetricsHook(run_dir));
  trainer.AddHook(MakeCheckpointHook(run_dir, cfg.Dump(), t.checkpoint_every));
  trainer.AddHook(MakeLrScheduleHook(o.lr, o.lr_schedule));  // after the metrics: they log the rate used
  trainer.AddHook(MakePlotHook(run_dir));
  trainer.AddHook(MakeProgressHook(t.log_every));
  trainer.Train();
  return trainer.state();
}

}  // namespace graspvs
