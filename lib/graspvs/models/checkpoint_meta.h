// The metadata record of a checkpoint (its "meta" entry, a JSON text): written by the trainer,
// read and checked on every load. Torch-free, so that its parser is fuzzed
// (tests/fuzz/fuzz_checkpoint_meta.cc) and its errors tested without an archive. Also the index
// of an ensemble's run folder, which readers check before they open any checkpoint.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace graspvs {

// The "format" field of the metadata record of every checkpoint graspvs writes.
inline constexpr const char* kCheckpointFormat = "graspvs-checkpoint-1";

struct CheckpointMeta {
  int64_t step = 0;            // optimiser steps done
  int epoch = 0;               // 0-based; == epochs when training finished
  int64_t batch_in_epoch = 0;  // batches of `epoch` done
  double best_score = -1e300;  // JSON has no infinity: a non-finite score is written as null
  double lr = 0;               // the optimiser's learning rate at the save
  nlohmann::json val;          // the task's last validation metrics (an object, or null)
  std::optional<uint32_t> weights_crc32;  // none in checkpoints written before the checksum
};

// Parses and checks a metadata text. Throws Error naming `path` when it is not JSON, not a
// graspvs checkpoint's record, or a field has the wrong type or an impossible value.
CheckpointMeta ParseCheckpointMeta(const std::string& text, const std::string& path);

// The text ParseCheckpointMeta reads back.
std::string CheckpointMetaJson(const CheckpointMeta& meta);

// The member run folders of an ensemble's run folder (train.ensemble > 1: its ensemble.json,
// the members' names relative to it), or nothing when `path_or_run` is a checkpoint file or a
// single model's run folder.
std::vector<std::string> EnsembleMembers(const std::string& path_or_run);

}  // namespace graspvs
