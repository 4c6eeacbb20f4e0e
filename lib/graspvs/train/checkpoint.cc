#include "graspvs/train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <filesystem>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {
at::Generator& CpuGenerator() {
  static at::Generator g = at::detail::getDefaultCPUGenerator();
  return g;
}
}  // namespace

void SaveCheckpoint(const std::string& path, torch::nn::Module& model,
                    const torch::optim::Optimizer& optimizer, const TrainState& s,
                    const std::string& config_yaml) {
  torch::serialize::OutputArchive archive, model_archive, optim_archive;
  model.save(model_archive);
  optimizer.save(optim_archive);
  archive.write("model", model_archive);
  archive.write("optimizer", optim_archive);
  CheckpointMeta meta;
  meta.step = s.step;
  meta.epoch = s.epoch;
  meta.batch_in_epoch = s.batch_in_epoch;
  meta.best_score = s.best_score;
  meta.lr = optimizer.param_groups().at(0).options().get_lr();
  meta.val = s.val;
  meta.weights_crc32 = WeightsCrc32(model);
  archive.write("meta", c10::IValue(CheckpointMetaJson(meta)));
  archive.write("config", c10::IValue(config_yaml));
  {
    std::lock_guard<std::mutex> lock(CpuGenerator().mutex());
    archive.write("rng", CpuGenerator().get_state(), /*is_buffer=*/true);
  }
  fs::create_directories(fs::path(path).parent_path());
  WriteAtomically(path, [&](const std::string& tmp) { archive.save_to(tmp); });
}

void RestoreCheckpoint(const std::string& path, torch::nn::Module& model,
                       torch::optim::Optimizer& optimizer, TrainState& state, const torch::Device& device) {
  CheckpointFile f = OpenCheckpoint(path, device);  // the optimiser's state lands beside its weights
  LoadCheckpointWeights(f, model);
  try {
    torch::serialize::InputArchive optim_archive;
    f.archive.read("optimizer", optim_archive);
    optimizer.load(optim_archive);
    // LibTorch's own load() does not restore the learning rate: set it from the meta.
    for (auto& g : optimizer.param_groups()) g.options().set_lr(f.meta.lr);
  } catch (const c10::Error& e) {
    throw Error(path + ": its optimiser state does not fit (" + e.what_without_backtrace() + ")");
  }
  state.step = f.meta.step;
  state.epoch = f.meta.epoch;
  state.batch_in_epoch = f.meta.batch_in_epoch;
  state.best_score = f.meta.best_score;
  state.val = f.meta.val;
  torch::Tensor rng;
  f.archive.read("rng", rng, /*is_buffer=*/true);
  std::lock_guard<std::mutex> lock(CpuGenerator().mutex());
  CpuGenerator().set_state(rng.to(torch::kCPU));
}

}  // namespace graspvs
