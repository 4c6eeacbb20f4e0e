#include "graspvs/models/checkpoint_meta.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"

namespace graspvs {

namespace {
// A counter: a whole number in [0, max]. Absent keys are an error (every writer wrote them).
int64_t Counter(const nlohmann::json& m, const char* key, int64_t max, const std::string& path) {
  const auto it = m.find(key);
  if (it == m.end()) throw Error(path + ": damaged checkpoint metadata: no '" + key + "'");
  const bool ok = it->is_number_unsigned() ? it->get<uint64_t>() <= static_cast<uint64_t>(max)
                                           : it->is_number_integer() && it->get<int64_t>() >= 0 && it->get<int64_t>() <= max;
  if (!ok)
    throw Error(path + ": damaged checkpoint metadata: '" + key + "' must be a whole number in [0, " +
                std::to_string(max) + "], got " + it->dump());
  return it->get<int64_t>();
}
}  // namespace

CheckpointMeta ParseCheckpointMeta(const std::string& text, const std::string& path) {
  const nlohmann::json m = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (m.is_discarded() || !m.is_object())
    throw Error(path + ": not a graspvs checkpoint (its meta record is not a JSON object)");
  const auto format = m.find("format");
  if (format == m.end() || !format->is_string() || format->get<std::string>() != kCheckpointFormat)
    throw Error(path + ": unknown checkpoint format " + (format == m.end() ? std::string("(none)") : format->dump()) +
                " (this graspvs reads " + kCheckpointFormat + ")");
  CheckpointMeta out;
  out.step = Counter(m, "step", std::numeric_limits<int64_t>::max(), path);
  out.epoch = static_cast<int>(Counter(m, "epoch", std::numeric_limits<int>::max(), path));
  out.batch_in_epoch = Counter(m, "batch_in_epoch", std::numeric_limits<int64_t>::max(), path);
  if (const auto s = m.find("best_score"); s != m.end() && !s->is_null()) {
    if (!s->is_number()) throw Error(path + ": damaged checkpoint metadata: 'best_score' must be a number, got " + s->dump());
    out.best_score = s->get<double>();
  }
  const auto lr = m.find("lr");
  if (lr == m.end() || !lr->is_number() || !std::isfinite(lr->get<double>()) || lr->get<double>() < 0)
    throw Error(path + ": damaged checkpoint metadata: 'lr' must be a finite number >= 0" +
                (lr == m.end() ? std::string() : ", got " + lr->dump()));
  out.lr = lr->get<double>();
  if (const auto v = m.find("val"); v != m.end()) {
    if (!v->is_object() && !v->is_null())
      throw Error(path + ": damaged checkpoint metadata: 'val' must be an object, got " + v->dump());
    out.val = *v;
  }
  if (const auto c = m.find("weights_crc32"); c != m.end()) {
    if (!c->is_number_unsigned() || c->get<uint64_t>() > 0xffffffffu)
      throw Error(path + ": damaged checkpoint metadata: 'weights_crc32' must be a 32-bit unsigned number, got " + c->dump());
    out.weights_crc32 = static_cast<uint32_t>(c->get<uint64_t>());
  }
  return out;
}

std::string CheckpointMetaJson(const CheckpointMeta& meta) {
  nlohmann::json m = {
      {"format", kCheckpointFormat},
      {"step", meta.step},
      {"epoch", meta.epoch},
      {"batch_in_epoch", meta.batch_in_epoch},
      {"best_score", meta.best_score},
      {"lr", meta.lr},
      {"val", meta.val},
  };
  if (meta.weights_crc32) m["weights_crc32"] = *meta.weights_crc32;
  return m.dump();
}

namespace fs = std::filesystem;

std::vector<std::string> EnsembleMembers(const std::string& p) {
  const fs::path index = fs::path(p) / "ensemble.json";
  if (!fs::is_directory(p) || !fs::exists(index)) return {};
  const nlohmann::json j = ReadJsonFile(index.string());
  std::vector<std::string> members;
  if (!j.contains("members") || !j["members"].is_array() || j["members"].empty())
    throw Error(index.string() + ": \"members\" must be a non-empty list of member folders");
  for (const auto& m : j["members"]) {
    if (!m.is_string()) throw Error(index.string() + ": \"members\" must list folder names");
    members.push_back((fs::path(p) / m.get<std::string>()).string());  // relative to the run folder
  }
  return members;
}

}  // namespace graspvs
