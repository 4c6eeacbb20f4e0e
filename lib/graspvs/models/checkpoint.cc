#include "graspvs/models/checkpoint.h"

#include <torch/torch.h>

#include <zlib.h>

#include <filesystem>

#include "graspvs/common/error.h"

namespace fs = std::filesystem;

namespace graspvs {

CheckpointFile OpenCheckpoint(const std::string& path, const torch::Device& device) {
  if (!fs::is_regular_file(path)) throw Error(path + ": no such checkpoint");
  CheckpointFile f;
  f.path = path;
  try {
    f.archive.load_from(path, device);
  } catch (const c10::Error& e) {
    throw Error(path + ": not a graspvs checkpoint (" + e.what_without_backtrace() + ")");
  }
  c10::IValue v;
  if (!f.archive.try_read("meta", v) || !v.isString())
    throw Error(path + ": not a graspvs checkpoint (no meta record)");
  f.meta = ParseCheckpointMeta(v.toStringRef(), path);
  return f;
}

std::string CheckpointConfig(const std::string& path) {
  CheckpointFile f = OpenCheckpoint(path);
  return CheckpointConfig(f);
}

std::string CheckpointConfig(CheckpointFile& file) {
  c10::IValue v;
  if (!file.archive.try_read("config", v) || !v.isString())
    throw Error(file.path + ": checkpoint holds no config");
  return v.toStringRef();
}

uint32_t WeightsCrc32(const torch::nn::Module& model) {
  uLong crc = crc32(0L, Z_NULL, 0);
  auto add = [&crc](const std::string& name, const torch::Tensor& t) {
    crc = crc32(crc, reinterpret_cast<const Bytef*>(name.data()), static_cast<uInt>(name.size()));
    const torch::Tensor c = t.detach().to(torch::kCPU).contiguous();
    crc = crc32(crc, static_cast<const Bytef*>(c.data_ptr()), static_cast<uInt>(c.numel() * c.element_size()));
  };
  for (const auto& p : model.named_parameters()) add(p.key(), p.value());
  for (const auto& b : model.named_buffers()) add(b.key(), b.value());
  return static_cast<uint32_t>(crc);
}

void LoadCheckpointWeights(CheckpointFile& f, torch::nn::Module& model) {
  try {
    torch::serialize::InputArchive model_archive;
    f.archive.read("model", model_archive);
    model.load(model_archive);
  } catch (const c10::Error& e) {
    throw Error(f.path + ": does not fit this model (" + e.what_without_backtrace() + ")");
  }
  if (f.meta.weights_crc32) {  // checkpoints written before the checksum have none
    const uint32_t want = *f.meta.weights_crc32, got = WeightsCrc32(model);
    if (want != got)
      throw Error(f.path + ": damaged: its weights do not match their checksum (CRC-32 " + std::to_string(got) +
                  ", saved " + std::to_string(want) + "); use another checkpoint or train again");
  }
}

void LoadCheckpointWeights(const std::string& path, torch::nn::Module& model, const torch::Device& device) {
  CheckpointFile f = OpenCheckpoint(path, device);
  LoadCheckpointWeights(f, model);
}

std::string ResolveCheckpoint(const std::string& p) {
  if (const auto members = EnsembleMembers(p); !members.empty())
    throw Error(p + ": an ensemble of " + std::to_string(members.size()) +
                " models (ensemble.json), not one checkpoint: give one member's folder, " + members[0]);
  if (fs::is_directory(p)) {
    const fs::path best = fs::path(p) / "checkpoints" / "best.pt";
    if (!fs::exists(best)) throw Error(p + ": run folder without checkpoints/best.pt");
    return best.string();
  }
  if (!fs::exists(p)) throw Error(p + ": no such checkpoint or run folder");
  return p;
}

}  // namespace graspvs
