// The standard hooks of a training run. Order matters only in that CheckpointHook reads the
// validation result the loop stored in TrainState::val.
#pragma once

#include <memory>
#include <string>

#include "graspvs/train/trainer.h"

namespace graspvs {

// checkpoints/last.pt at each epoch end, every `every` steps (0: off) and when the run stops;
// checkpoints/best.pt at each epoch end whose validation score improves, or at every epoch end
// when `select` is "last" or the task has no validation split (its Validate() gives no "score");
// if no epoch finished, at stop.
std::unique_ptr<Hook> MakeCheckpointHook(const std::string& run_dir, const std::string& config_yaml,
                                         int64_t every, const std::string& select = "val");
// metrics.jsonl: one line per step ({"kind": "step", ...}) and per epoch ({"kind": "epoch", ...}).
// On resume, lines past the checkpoint are dropped first so the log matches the run.
std::unique_ptr<Hook> MakeMetricsHook(const std::string& run_dir);
// loss.png: training loss per step and validation loss per epoch, redrawn at each epoch end.
std::unique_ptr<Hook> MakePlotHook(const std::string& run_dir);
// Sets the learning rate before every step from the step count alone: lr (constant) or
// lr * (1 + cos(pi step / steps)) / 2 (cosine, steps = epochs x batches), so a resumed run
// steps with the same rates as an uninterrupted one.
std::unique_ptr<Hook> MakeLrScheduleHook(double lr, const std::string& schedule);
// A progress bar with loss, images/s and ETA on a terminal; plain lines every `every` steps
// otherwise (a log file, CI).
std::unique_ptr<Hook> MakeProgressHook(int every);

}  // namespace graspvs
