// Nadam (Dozat 2016) with Keras 2.2.4 semantics, which the paper trained the grasp CNN with.
// LibTorch 1.13 ships no Nadam; this one is modelled on its torch::optim::Adam.
//
// Per step t = 1, 2, ... (Keras 2.2.4 keras/optimizers.py, Nadam.get_updates):
//   mu_t      = beta1 * (1 - 0.5 * 0.96^(t * schedule_decay))        momentum_cache_t
//   mu_{t+1}  = beta1 * (1 - 0.5 * 0.96^((t + 1) * schedule_decay))  momentum_cache_t_1
//   P_t       = P_{t-1} * mu_t   (P_0 = 1)                           m_schedule_new
//   m_t       = beta1 * m + (1 - beta1) * g ;  v_t = beta2 * v + (1 - beta2) * g^2
//   m_bar     = (1 - mu_t) * g / (1 - P_t) + mu_{t+1} * m_t / (1 - P_t * mu_{t+1})
//   p        -= lr * m_bar / (sqrt(v_t / (1 - beta2^t)) + eps)
// Keras keeps one P (m_schedule) for the whole model; here it lives in each parameter's state,
// as in PyTorch. The two agree while every parameter gets a gradient at every step (always so
// for a plain model); a parameter that skips steps keeps its own t and P.
//
// PyTorch's torch.optim.NAdam (eps=1e-7, momentum_decay=0.004) is the same algorithm, eps in
// the same place (outside the sqrt) and the same beta2^t correction, but in PyTorch 1.13 only
// its foreach=True path is: the default single-tensor path multiplies mu_t in twice
// (1 - P_t * mu_t * mu_{t+1}), fixed upstream in pytorch/pytorch#92699 (PyTorch 2.0).
// tests/optim/nadam_reference.py measures both against the formulas above.
#pragma once

#include <torch/optim/optimizer.h>

#include <string>
#include <vector>

namespace graspvs {

struct NadamOptions : public torch::optim::OptimizerCloneableOptions<NadamOptions> {
  // Implicit on purpose: LibTorch's load() builds options as `NadamOptions(0)`, so this
  // constructor must not validate; Nadam's constructor does.
  NadamOptions(double lr = 0.002);  // NOLINT(google-explicit-constructor)
  TORCH_ARG(double, lr) = 0.002;
  TORCH_ARG(double, beta1) = 0.9;
  TORCH_ARG(double, beta2) = 0.999;
  TORCH_ARG(double, eps) = 1e-7;  // Keras' K.epsilon(), not PyTorch's 1e-8 default
  TORCH_ARG(double, schedule_decay) = 0.004;

 public:
  // Empty if valid, else the first violated constraint in words, e.g. "lr must be > 0 (got 0)".
  std::string Validate() const;

  void serialize(torch::serialize::InputArchive& archive) override;
  void serialize(torch::serialize::OutputArchive& archive) const override;
  double get_lr() const override;
  void set_lr(double lr) override;
  friend bool operator==(const NadamOptions& lhs, const NadamOptions& rhs);
};

struct NadamParamState : public torch::optim::OptimizerCloneableParamState<NadamParamState> {
  TORCH_ARG(int64_t, step) = 0;
  TORCH_ARG(torch::Tensor, exp_avg);
  TORCH_ARG(torch::Tensor, exp_avg_sq);
  // Keras' m_schedule, the running product of mu_t. A double, not a tensor as in PyTorch:
  // it is a scalar and the extra precision is free.
  TORCH_ARG(double, mu_product) = 1.0;

 public:
  void serialize(torch::serialize::InputArchive& archive) override;
  void serialize(torch::serialize::OutputArchive& archive) const override;
  friend bool operator==(const NadamParamState& lhs, const NadamParamState& rhs);
};

class Nadam : public torch::optim::Optimizer {
 public:
  // Throws std::invalid_argument with NadamOptions::Validate()'s text if the defaults or any
  // group's options are invalid. Groups added later with add_param_group() are not checked
  // (LibTorch's add_param_group is not virtual).
  explicit Nadam(std::vector<torch::optim::OptimizerParamGroup> param_groups,
                 NadamOptions defaults = {});
  explicit Nadam(std::vector<torch::Tensor> params, NadamOptions defaults = {});

  torch::Tensor step(LossClosure closure = nullptr) override;
  void save(torch::serialize::OutputArchive& archive) const override;
  // Restores each parameter's state and, unlike LibTorch 1.13's own optimizers (whose shared
  // helper reads the saved group options and drops them), each group's options too, as
  // PyTorch's load_state_dict does.
  void load(torch::serialize::InputArchive& archive) override;
};

}  // namespace graspvs
