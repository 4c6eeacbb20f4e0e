#include "graspvs/train/trainer.h"

#include <torch/torch.h>

#include <chrono>

#include "graspvs/common/error.h"
#include "graspvs/train/data_parallel.h"

namespace graspvs {

bool HasValidationScore(const nlohmann::json& val) {
  return val.is_object() && val.contains("score") && val["score"].is_number();
}

Trainer::Trainer(TrainTask& task, torch::optim::Optimizer& optimizer, int epochs,
                 int64_t max_steps)
    : task_(task), optimizer_(optimizer) {
  state_.epochs = epochs;
  state_.max_steps = max_steps;
  state_.batches_per_epoch = task.BatchesPerEpoch();
}

void Trainer::SetDataParallel(DataParallel* dp) {
  dp_ = dp;
  state_.world_size = dp ? dp->world_size() : 1;
}

void Trainer::Train() {
  using Clock = std::chrono::steady_clock;
  for (auto& h : hooks_) h->BeforeTrain(*this);
  const auto steps_left = [this] { return state_.max_steps == 0 || state_.step < state_.max_steps; };
  while (state_.epoch < state_.epochs && !state_.stopped_early && steps_left()) {  // a resumed run may be done
    task_.model()->train();
    task_.BeginEpoch(state_.epoch, state_.batch_in_epoch);
    double loss_sum = 0;
    int64_t loss_n = 0;
    auto t0 = Clock::now();
    torch::Tensor loss;
    int batch_size = 0;
    while (task_.NextLoss(&loss, &batch_size)) {
      optimizer_.zero_grad();
      loss.backward();
      state_.loss = loss.item<double>();
      if (dp_) state_.loss = dp_->AllReduceGradients(*task_.model(), state_.loss);
      optimizer_.step();
      if (!std::isfinite(state_.loss))
        throw Error("training diverged: loss is " + std::to_string(state_.loss) + " at step " +
                    std::to_string(state_.step + 1) + " (try a lower optim.lr)");
      state_.batch_size = batch_size;
      state_.data_seconds = task_.LastDataWaitSeconds();
      if (dp_) state_.sync_seconds = dp_->TakeSyncSeconds();
      ++state_.step;
      ++state_.batch_in_epoch;
      const auto t1 = Clock::now();
      state_.step_seconds = std::chrono::duration<double>(t1 - t0).count();
      t0 = t1;
      loss_sum += state_.loss;
      ++loss_n;
      for (auto& h : hooks_) h->AfterStep(*this);
      if (!steps_left()) {
        state_.stopped_early = state_.batch_in_epoch < state_.batches_per_epoch;
        break;
      }
    }
    state_.epoch_loss = loss_n ? loss_sum / loss_n : 0;
    if (state_.stopped_early) break;  // mid-epoch: last.pt is written by AfterTrain
    ++state_.epoch;
    state_.batch_in_epoch = 0;
    torch::NoGradGuard no_grad;
    task_.model()->eval();
    state_.val = task_.Validate();
    for (auto& h : hooks_) h->AfterEpoch(*this);
    if (!steps_left()) break;
  }
  for (auto& h : hooks_) h->AfterTrain(*this);
}

}  // namespace graspvs
