#include "graspvs/models/checkpoint.h"

#include <torch/torch.h>

#include <filesystem>

#include "graspvs/common/error.h"

namespace fs = std::filesystem;

namespace graspvs {

CheckpointFile OpenCheckpoint(const std::string& path) {
  if (!fs::is_regular_file(path)) throw Error(path + ": no such checkpoint");
  CheckpointFile f;
  f.path = path;
  try {
    f.archive.load_from(path);
  } catch (const c10::Error& e) {
    throw Error(path + ": not a graspvs checkpoint (" + e.what_without_backtrace() + ")");
  }
  c10::IValue v;
  if (!f.archive.try_read("meta", v) || !v.isString())
    throw Error(path + ": not a graspvs checkpoint (no meta record)");
  f.meta = nlohmann::json::parse(v.toStringRef());
  if (f.meta.value("format", "") != kCheckpointFormat)
    throw Error(path + ": unknown checkpoint format '" + f.meta.value("format", "") + "'");
  return f;
}

std::string CheckpointConfig(const std::string& path) {
  CheckpointFile f = OpenCheckpoint(path);
  c10::IValue v;
  if (!f.archive.try_read("config", v) || !v.isString())
    throw Error(path + ": checkpoint holds no config");
  return v.toStringRef();
}

void LoadCheckpointWeights(CheckpointFile& f, torch::nn::Module& model) {
  try {
    torch::serialize::InputArchive model_archive;
    f.archive.read("model", model_archive);
    model.load(model_archive);
  } catch (const c10::Error& e) {
    throw Error(f.path + ": does not fit this model (" + e.what_without_backtrace() + ")");
  }
}

void LoadCheckpointWeights(const std::string& path, torch::nn::Module& model) {
  CheckpointFile f = OpenCheckpoint(path);
  LoadCheckpointWeights(f, model);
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
