#include "graspvs/train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <filesystem>

#include "graspvs/common/error.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {
constexpr const char* kFormat = "graspvs-checkpoint-1";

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
  const nlohmann::json meta = {
      {"format", kFormat},
      {"step", s.step},
      {"epoch", s.epoch},
      {"batch_in_epoch", s.batch_in_epoch},
      {"best_score", s.best_score},
      {"lr", optimizer.param_groups().at(0).options().get_lr()},
      {"val", s.val},
  };
  archive.write("meta", c10::IValue(meta.dump()));
  archive.write("config", c10::IValue(config_yaml));
  {
    std::lock_guard<std::mutex> lock(CpuGenerator().mutex());
    archive.write("rng", CpuGenerator().get_state(), /*is_buffer=*/true);
  }
  const std::string tmp = path + ".tmp";
  fs::create_directories(fs::path(path).parent_path());
  archive.save_to(tmp);
  fs::rename(tmp, path);
}

namespace {
torch::serialize::InputArchive Open(const std::string& path) {
  if (!fs::is_regular_file(path)) throw Error(path + ": no such checkpoint");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw Error(path + ": not a graspvs checkpoint (" + e.what_without_backtrace() + ")");
  }
  return archive;
}

nlohmann::json Meta(torch::serialize::InputArchive& archive, const std::string& path) {
  c10::IValue v;
  if (!archive.try_read("meta", v) || !v.isString())
    throw Error(path + ": not a graspvs checkpoint (no meta record)");
  nlohmann::json meta = nlohmann::json::parse(v.toStringRef());
  if (meta.value("format", "") != kFormat)
    throw Error(path + ": unknown checkpoint format '" + meta.value("format", "") + "'");
  return meta;
}
}  // namespace

std::string CheckpointConfig(const std::string& path) {
  auto archive = Open(path);
  Meta(archive, path);
  c10::IValue v;
  if (!archive.try_read("config", v) || !v.isString())
    throw Error(path + ": checkpoint holds no config");
  return v.toStringRef();
}

void LoadCheckpoint(const std::string& path, torch::nn::Module& model,
                    torch::optim::Optimizer* optimizer, TrainState* state) {
  auto archive = Open(path);
  const nlohmann::json meta = Meta(archive, path);
  try {
    torch::serialize::InputArchive model_archive;
    archive.read("model", model_archive);
    model.load(model_archive);
    if (optimizer) {
      torch::serialize::InputArchive optim_archive;
      archive.read("optimizer", optim_archive);
      optimizer->load(optim_archive);
      // LibTorch's own load() does not restore the learning rate: set it from the meta.
      for (auto& g : optimizer->param_groups()) g.options().set_lr(meta.at("lr").get<double>());
    }
  } catch (const c10::Error& e) {
    throw Error(path + ": does not fit this model (" + e.what_without_backtrace() + ")");
  }
  if (state) {
    state->step = meta.at("step");
    state->epoch = meta.at("epoch");
    state->batch_in_epoch = meta.at("batch_in_epoch");
    state->best_score = meta.at("best_score");
    state->val = meta.at("val");
    torch::Tensor rng;
    archive.read("rng", rng, /*is_buffer=*/true);
    std::lock_guard<std::mutex> lock(CpuGenerator().mutex());
    CpuGenerator().set_state(rng);
  }
}

std::string ResolveCheckpoint(const std::string& p) {
  if (fs::is_directory(p)) {
    const fs::path best = fs::path(p) / "checkpoints" / "best.pt";
    if (!fs::exists(best)) throw Error(p + ": run folder without checkpoints/best.pt");
    return best.string();
  }
  if (!fs::exists(p)) throw Error(p + ": no such checkpoint or run folder");
  return p;
}

}  // namespace graspvs
