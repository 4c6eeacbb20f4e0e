#include "graspvs/train/run.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "graspvs/common/error.h"
#include "graspvs/models/checkpoint.h"
#include "graspvs/optim/nadam.h"
#include "graspvs/train/checkpoint.h"
#include "graspvs/train/hooks.h"
#include "graspvs/train/launch.h"

namespace fs = std::filesystem;

namespace graspvs {

LogFile::LogFile(const std::string& path) {
  auto sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path);
  sink->set_pattern("[%Y-%m-%d %H:%M:%S] %l: %v");
  // Every line reaches the file as it is logged: after a kill -9 the log shows how far it got.
  spdlog::default_logger()->flush_on(spdlog::level::info);
  spdlog::default_logger()->sinks().push_back(sink);
  sink_ = sink;
}

LogFile::~LogFile() {
  auto& sinks = spdlog::default_logger()->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(),
                          std::static_pointer_cast<spdlog::sinks::sink>(sink_)),
              sinks.end());
}

torch::Device TrainingDevice(const Config& cfg, const TrainOptions& t, bool distributed) {
  const torch::Device device(t.device);  // the name is checked by TrainOptions::Validate
  if (device.is_cpu()) return device;
  const int64_t count = torch::cuda::device_count();
  if (count == 0)
    throw cfg.Invalid("train.device", "is " + t.device +
                                          ", but this LibTorch sees no CUDA device (Debian's is built for the CPU "
                                          "only): use cpu, or a LibTorch built with CUDA on a machine with a GPU");
  if (device.has_index() && device.index() >= count)
    throw cfg.Invalid("train.device", "is " + t.device + ", but this machine has " + std::to_string(count) +
                                          " CUDA device(s), cuda:0 .. cuda:" + std::to_string(count - 1));
  if (distributed)
    throw cfg.Invalid("train.device", "is " + t.device +
                                          ": data-parallel ranks train on the CPU only (Gloo; this build has no "
                                          "NCCL): use cpu, or one process");
  return device;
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

RunFolderLock::RunFolderLock(const std::string& run_dir) {
  const std::string path = run_dir + "/.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(run_dir + ": cannot create the run folder's lock " + path + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw Error(run_dir + " is in use by another graspvs process (train or resume): wait for it, or stop it first");
  }
}

RunFolderLock::~RunFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

namespace {
// What a run writes before its first checkpoint: removed when a run fails or never saved a step.
const char* const kRunFiles[] = {"config.yaml", "splits.json", "train.log", "metrics.jsonl", "loss.png", "checkpoints"};

bool HasCheckpoint(const std::string& run_dir) {
  return fs::exists(run_dir + "/checkpoints/last.pt") || fs::exists(run_dir + "/checkpoints/best.pt");
}

void RemoveRunFiles(const std::string& run_dir) {
  std::error_code ec;
  for (const char* name : kRunFiles) fs::remove_all(fs::path(run_dir) / name, ec);
}
}  // namespace

nlohmann::json NewRun(const std::string& run_dir, const std::function<nlohmann::json()>& body) {
  const bool started = fs::exists(run_dir + "/config.yaml") || fs::exists(run_dir + "/checkpoints");
  // A graspvs run always opens train.log first; a folder with run files but no train.log is
  // someone else's, and is left alone.
  if (HasCheckpoint(run_dir) || (started && !fs::exists(run_dir + "/train.log")))
    throw Error(run_dir + " already holds a run: resume it with --resume " + run_dir +
                " or choose another --out");
  const bool created = !fs::exists(run_dir);
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw Error(run_dir + ": cannot create the run folder: " + ec.message());
  const RunFolderLock lock(run_dir);
  if (started) {  // killed before its first checkpoint: nothing to resume, so start over
    spdlog::warn("{}: a run that never saved a step: starting it over", run_dir);
    RemoveRunFiles(run_dir);
  }
  fs::create_directories(run_dir + "/checkpoints");
  try {
    return body();
  } catch (...) {
    if (!HasCheckpoint(run_dir)) {
      if (created) {
        fs::remove_all(run_dir, ec);
      } else {
        RemoveRunFiles(run_dir);
        fs::remove(run_dir + "/.lock", ec);  // as it was: the process is about to give up the lock
      }
    }
    throw;
  }
}

nlohmann::json LockedRun(const std::string& run_dir, const std::function<nlohmann::json()>& body) {
  const RunFolderLock lock(run_dir);
  return body();
}

Config ResumableConfig(const std::string& run_dir, const std::vector<std::string>& overrides) {
  const std::string config = run_dir + "/config.yaml";
  if (!fs::exists(config)) throw Error(run_dir + ": not a run folder (no config.yaml)");
  if (!fs::exists(run_dir + "/checkpoints/last.pt"))
    throw Error(run_dir + ": no checkpoints/last.pt to resume from");
  return Config::Load(config, overrides);
}

TrainState RunTrainer(TrainTask& task, torch::optim::Optimizer& optimizer, const OptimOptions& o,
                      const TrainOptions& t, const Config& cfg, const std::string& run_dir, bool resume,
                      DataParallel* dp, const torch::Device& device) {
  Trainer trainer(task, optimizer, t.epochs, t.max_steps);
  trainer.SetDataParallel(dp);
  if (resume) {
    RestoreCheckpoint(run_dir + "/checkpoints/last.pt", *task.model(), optimizer, trainer.state(), device);
    spdlog::info("resumed at epoch {} step {}", trainer.state().epoch, trainer.state().step);
  } else if (!t.init.empty()) {  // fine-tuning: the weights of another run, a fresh optimiser
    const std::string path = ResolveCheckpoint(t.init);
    LoadCheckpointWeights(path, *task.model(), device);
    spdlog::info("weights from {}", path);
  }
  if (!device.is_cpu()) spdlog::info("train.device {}", t.device);
  const bool writer = WritesRunFolder(dp);
  if (cfg.Get<std::string>("train.precision") == "auto")
    spdlog::info("train.precision auto: {} (this CPU {} AVX-512 BF16)", ToString(t.precision),
                 CpuHasBf16() ? "has" : "has no");
  if (t.precision == Precision::kBFloat16 && !CpuHasBf16())
    spdlog::warn("train.precision bfloat16: this CPU has no AVX-512 BF16, so bfloat16 is emulated and "
                 "slower than float32");
  if (dp)
    spdlog::info("data-parallel: rank {} of {} processes, global batch {} ({} a process)", dp->rank(), dp->world_size(),
                 t.batch_size, (t.batch_size + dp->world_size() - 1) / dp->world_size());
  if (writer) trainer.AddHook(MakeMetricsHook(run_dir));
  if (writer) trainer.AddHook(MakeCheckpointHook(run_dir, cfg.Dump(), t.checkpoint_every, t.select));
  trainer.AddHook(MakeLrScheduleHook(o.lr, o.lr_schedule));  // after the metrics: they log the rate used
  if (writer) trainer.AddHook(MakePlotHook(run_dir));
  if (writer) trainer.AddHook(MakeProgressHook(t.log_every));
  trainer.Train();
  return trainer.state();
}

nlohmann::json RunInWorld(const Config& cfg, const TrainOptions& t, const std::string& run_dir, bool resume,
                          const std::function<nlohmann::json(const std::string&, const std::function<nlohmann::json()>&)>& folder,
                          const std::function<nlohmann::json(DataParallel*, const torch::Device&)>& body) {
  const WorldEnv env = WorldEnv::FromEnvironment();
  // A device this run cannot use fails before any file is written.
  const torch::Device device = TrainingDevice(cfg, t, env.distributed());
  if (!env.distributed()) return folder(run_dir, [&] { return body(nullptr, device); });
  // The ranks meet before rank 0 touches the folder: a refused start leaves nothing behind.
  DataParallel dp(env, std::string(resume ? "resume" : "train") + "\n" + cfg.Dump(), t.collective_timeout_s);
  if (dp.rank() != 0) {
    spdlog::set_level(spdlog::level::warn);  // rank 0 reports for the world
    return body(&dp, device);
  }
  return folder(run_dir, [&] { return body(&dp, device); });
}

}  // namespace graspvs
