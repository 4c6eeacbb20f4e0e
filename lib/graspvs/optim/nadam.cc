#include "graspvs/optim/nadam.h"

#include <torch/optim/serialize.h>
#include <torch/serialize/archive.h>
#include <torch/utils.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace graspvs {
namespace {

std::string Violation(const char* constraint, double got) {
  std::ostringstream os;
  os << constraint << " (got " << got << ")";
  return os.str();
}

// Validated before the base class copies it into every group that has no options of its own.
NadamOptions Checked(const NadamOptions& options) {
  const std::string error = options.Validate();
  if (!error.empty()) throw std::invalid_argument(error);
  return options;
}

}  // namespace

NadamOptions::NadamOptions(double lr) : lr_(lr) {}

std::string NadamOptions::Validate() const {
  // Written as !(ok) so that NaN fails too.
  if (!(lr() > 0)) return Violation("lr must be > 0", lr());
  if (!(beta1() >= 0 && beta1() < 1)) return Violation("beta1 must be in [0, 1)", beta1());
  if (!(beta2() >= 0 && beta2() < 1)) return Violation("beta2 must be in [0, 1)", beta2());
  if (!(eps() > 0)) return Violation("eps must be > 0", eps());
  if (!(schedule_decay() >= 0)) return Violation("schedule_decay must be >= 0", schedule_decay());
  return {};
}

bool operator==(const NadamOptions& lhs, const NadamOptions& rhs) {
  return lhs.lr() == rhs.lr() && lhs.beta1() == rhs.beta1() && lhs.beta2() == rhs.beta2() &&
         lhs.eps() == rhs.eps() && lhs.schedule_decay() == rhs.schedule_decay();
}

void NadamOptions::serialize(torch::serialize::OutputArchive& archive) const {
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(lr);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(beta1);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(beta2);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(eps);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(schedule_decay);
}

void NadamOptions::serialize(torch::serialize::InputArchive& archive) {
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(double, lr);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(double, beta1);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(double, beta2);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(double, eps);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(double, schedule_decay);
}

double NadamOptions::get_lr() const { return lr(); }
void NadamOptions::set_lr(double lr) { this->lr(lr); }

bool operator==(const NadamParamState& lhs, const NadamParamState& rhs) {
  return lhs.step() == rhs.step() && torch::equal(lhs.exp_avg(), rhs.exp_avg()) &&
         torch::equal(lhs.exp_avg_sq(), rhs.exp_avg_sq()) && lhs.mu_product() == rhs.mu_product();
}

void NadamParamState::serialize(torch::serialize::OutputArchive& archive) const {
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(step);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(exp_avg);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(exp_avg_sq);
  _TORCH_OPTIM_SERIALIZE_TORCH_ARG(mu_product);
}

void NadamParamState::serialize(torch::serialize::InputArchive& archive) {
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(int64_t, step);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(torch::Tensor, exp_avg);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(torch::Tensor, exp_avg_sq);
  _TORCH_OPTIM_DESERIALIZE_TORCH_ARG(double, mu_product);
}

Nadam::Nadam(std::vector<torch::optim::OptimizerParamGroup> param_groups, NadamOptions defaults)
    : Optimizer(std::move(param_groups), std::make_unique<NadamOptions>(Checked(defaults))) {
  for (const auto& group : param_groups_) {
    const auto* options = dynamic_cast<const NadamOptions*>(&group.options());
    if (options == nullptr) {
      throw std::invalid_argument("Nadam: a param group has non-Nadam options");
    }
    Checked(*options);
  }
}

Nadam::Nadam(std::vector<torch::Tensor> params, NadamOptions defaults)
    : Nadam(std::vector<torch::optim::OptimizerParamGroup>{
                torch::optim::OptimizerParamGroup(std::move(params))},
            std::move(defaults)) {}

torch::Tensor Nadam::step(LossClosure closure) {
  torch::NoGradGuard no_grad;
  torch::Tensor loss;
  if (closure != nullptr) {
    at::AutoGradMode enable_grad(true);
    loss = closure();
  }
  for (auto& group : param_groups_) {
    const auto& options = static_cast<const NadamOptions&>(group.options());
    const double beta1 = options.beta1(), beta2 = options.beta2();
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      const torch::Tensor& grad = p.grad();
      TORCH_CHECK(!grad.is_sparse(), "Nadam does not support sparse gradients");
      const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
      auto it = state_.find(key);
      if (it == state_.end()) {
        auto fresh = std::make_unique<NadamParamState>();
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        it = state_.emplace(key, std::move(fresh)).first;
      }
      auto& state = static_cast<NadamParamState&>(*it->second);

      state.step(state.step() + 1);
      const double t = static_cast<double>(state.step());
      const double mu = beta1 * (1 - 0.5 * std::pow(0.96, t * options.schedule_decay()));
      const double mu_next = beta1 * (1 - 0.5 * std::pow(0.96, (t + 1) * options.schedule_decay()));
      const double mu_product = state.mu_product() * mu;  // m_schedule_new
      const double mu_product_next = mu_product * mu_next;  // m_schedule_next
      state.mu_product(mu_product);

      state.exp_avg().mul_(beta1).add_(grad, 1 - beta1);
      state.exp_avg_sq().mul_(beta2).addcmul_(grad, grad, 1 - beta2);
      const torch::Tensor denom =
          state.exp_avg_sq().div(1 - std::pow(beta2, t)).sqrt_().add_(options.eps());
      // m_bar split in its gradient and momentum terms, so no temporary for it is needed.
      p.addcdiv_(grad, denom, -options.lr() * (1 - mu) / (1 - mu_product));
      p.addcdiv_(state.exp_avg(), denom, -options.lr() * mu_next / (1 - mu_product_next));
    }
  }
  return loss;
}

void Nadam::save(torch::serialize::OutputArchive& archive) const {
  torch::optim::serialize<NadamParamState, NadamOptions>(archive, *this);
}

void Nadam::load(torch::serialize::InputArchive& archive) {
  // Saved group options, read first so that an invalid archive changes nothing.
  torch::serialize::InputArchive groups_archive;
  archive.read("param_groups", groups_archive);
  std::vector<std::pair<std::vector<std::string>, std::unique_ptr<torch::optim::OptimizerOptions>>>
      saved;
  torch::optim::detail::serialize<NadamOptions>(groups_archive, saved);
  for (const auto& group : saved) Checked(static_cast<const NadamOptions&>(*group.second));

  // Per-parameter state; also checks that group count and sizes match.
  torch::optim::serialize<NadamParamState, NadamOptions>(archive, *this);
  for (size_t i = 0; i < saved.size(); ++i) {
    param_groups_[i].set_options(std::move(saved[i].second));
  }
}

}  // namespace graspvs
