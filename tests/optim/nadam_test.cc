#include "graspvs/optim/nadam.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef GRASPVS_SOURCE_DIR
#error "GRASPVS_SOURCE_DIR must name the repository root (the test runs a script from it)"
#endif
#ifndef GRASPVS_PYTHON
#define GRASPVS_PYTHON "python3"
#endif

namespace graspvs {
namespace {

// (a) Three steps on f(x, y) = 2 (x - 1)^2 + 0.5 (y + 2)^2 + 0.3 x y, two one-element
// parameters, against Keras 2.2.4's update written out in plain doubles. lr = 0.1 so that a
// wrong schedule term (e.g. PyTorch 1.13's mu_t counted twice) moves the result far past 1e-6.
TEST(NadamTest, FirstThreeStepsMatchKerasFormulasOnQuadratic) {
  const double lr = 0.1, beta1 = 0.9, beta2 = 0.999, eps = 1e-7, decay = 0.004;
  auto grad = [](const std::array<double, 2>& p) {
    return std::array<double, 2>{4 * (p[0] - 1) + 0.3 * p[1], (p[1] + 2) + 0.3 * p[0]};
  };

  std::array<double, 2> p{0.5, 0.25}, m{0, 0}, v{0, 0};
  double m_schedule = 1;
  torch::Tensor x = torch::full({1}, p[0], torch::kDouble).requires_grad_();
  torch::Tensor y = torch::full({1}, p[1], torch::kDouble).requires_grad_();
  Nadam opt({x, y}, NadamOptions(lr));

  for (int t = 1; t <= 3; ++t) {
    const auto g = grad(p);
    const double mc_t = beta1 * (1 - 0.5 * std::pow(0.96, t * decay));
    const double mc_t1 = beta1 * (1 - 0.5 * std::pow(0.96, (t + 1) * decay));
    const double m_schedule_new = m_schedule * mc_t;
    const double m_schedule_next = m_schedule * mc_t * mc_t1;
    m_schedule = m_schedule_new;
    for (int k = 0; k < 2; ++k) {
      const double g_prime = g[k] / (1 - m_schedule_new);
      m[k] = beta1 * m[k] + (1 - beta1) * g[k];
      const double m_prime = m[k] / (1 - m_schedule_next);
      v[k] = beta2 * v[k] + (1 - beta2) * g[k] * g[k];
      const double v_prime = v[k] / (1 - std::pow(beta2, t));
      const double m_bar = (1 - mc_t) * g_prime + mc_t1 * m_prime;
      p[k] -= lr * m_bar / (std::sqrt(v_prime) + eps);
    }

    opt.zero_grad();
    const torch::Tensor loss =
        2 * (x - 1).pow(2) + 0.5 * (y + 2).pow(2) + 0.3 * x * y;
    loss.sum().backward();
    opt.step();
    SCOPED_TRACE("step " + std::to_string(t));
    EXPECT_NEAR(x.item<double>(), p[0], 1e-6);
    EXPECT_NEAR(y.item<double>(), p[1], 1e-6);
  }
}

// (b) tests/optim/nadam_reference.py's output: the problem and PyTorch's trajectory.
struct Reference {
  int rows = 0, cols = 0;
  std::vector<double> x, y, init;
  std::vector<std::vector<double>> steps;  // steps[t - 1]: w..., b after step t
};

std::string PythonCommand() {
  // Debian's python3-torch lives in /usr/bin/python3; a pyenv or venv python3 first on PATH
  // does not see it, hence the override.
  const char* env = std::getenv("GRASPVS_PYTHON");
  const std::string python = env != nullptr && *env != '\0' ? env : GRASPVS_PYTHON;
  return python + " \"" GRASPVS_SOURCE_DIR "/tests/optim/nadam_reference.py\" 2>&1";
}

// Runs the script; on failure returns false with the reason in *error.
bool RunReference(Reference* ref, std::string* error) {
  const std::string cmd = PythonCommand();
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    *error = "popen failed for: " + cmd;
    return false;
  }
  std::string out;
  std::array<char, 4096> buf;
  for (size_t n; (n = fread(buf.data(), 1, buf.size(), pipe)) > 0;) out.append(buf.data(), n);
  const int status = pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0) {
    *error = "`" + cmd + "` exited with " + std::to_string(code) +
             (code == 127 ? " (python3 not found)" : "") +
             ". The PyTorch reference needs python3 with torch (Debian: python3-torch); set "
             "GRASPVS_PYTHON to such an interpreter if the first python3 on PATH lacks it. "
             "Output:\n" + out;
    return false;
  }

  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream in(line);
    std::string key;
    in >> key;
    auto read = [&in](std::vector<double>* vals, size_t n) {
      vals->resize(n);
      for (double& v : *vals) in >> v;
    };
    size_t n = 0;
    if (key == "x") {
      in >> ref->rows >> ref->cols;
      read(&ref->x, static_cast<size_t>(ref->rows * ref->cols));
    } else if (key == "y") {
      in >> n;
      read(&ref->y, n);
    } else if (key == "init") {
      in >> n;
      read(&ref->init, n);
    } else if (key == "step") {
      in >> n;
      ref->steps.emplace_back();
      read(&ref->steps.back(), ref->init.size());
      if (n != ref->steps.size()) in.setstate(std::ios::failbit);
    } else {
      continue;  // comments, interpreter warnings
    }
    if (in.fail()) {
      *error = "malformed line in the reference output: " + line + "\nOutput:\n" + out;
      return false;
    }
  }
  if (ref->rows == 0 || ref->init.size() != static_cast<size_t>(ref->cols) + 1 ||
      ref->y.size() != static_cast<size_t>(ref->rows) || ref->steps.size() != 50) {
    *error = "incomplete reference output:\n" + out;
    return false;
  }
  return true;
}

TEST(NadamTest, MatchesPyTorchNAdamOver50Steps) {
  Reference ref;
  std::string error;
  ASSERT_TRUE(RunReference(&ref, &error)) << error;

  // Double isolates the algorithm; float checks the optimiser as training will run it.
  for (const auto dtype : {torch::kDouble, torch::kFloat}) {
    SCOPED_TRACE(dtype == torch::kDouble ? "float64" : "float32");
    const auto opts = torch::TensorOptions().dtype(torch::kDouble);
    const torch::Tensor x = torch::tensor(ref.x, opts).view({ref.rows, ref.cols}).to(dtype);
    const torch::Tensor y = torch::tensor(ref.y, opts).to(dtype);
    const torch::Tensor init = torch::tensor(ref.init, opts).to(dtype);
    torch::Tensor w = init.slice(0, 0, ref.cols).clone().requires_grad_();
    torch::Tensor b = init.slice(0, ref.cols).clone().requires_grad_();
    Nadam opt({w, b}, NadamOptions(0.002));

    double worst = 0;
    for (size_t t = 1; t <= ref.steps.size(); ++t) {
      opt.step([&] {
        opt.zero_grad();
        torch::Tensor loss = (torch::matmul(x, w) + b - y).pow(2).mean();
        loss.backward();
        return loss;
      });
      const torch::Tensor now = torch::cat({w, b}).detach().to(torch::kDouble);
      for (size_t k = 0; k < ref.init.size(); ++k) {
        const double got = now[static_cast<int64_t>(k)].item<double>();
        const double want = ref.steps[t - 1][k];
        const double rel = std::abs(got - want) / std::abs(want);  // |want| > 0.25 throughout
        worst = std::max(worst, rel);
        ASSERT_LE(rel, 1e-5) << "step " << t << " param " << k << ": " << got << " vs " << want;
      }
    }
    std::printf("[          ] %s: max relative difference to PyTorch over 50 steps: %.3g\n",
                dtype == torch::kDouble ? "float64" : "float32", worst);
  }
}

// (c) save after 5 steps, load into a fresh optimiser over fresh copies, step both 5 more.
TEST(NadamTest, SaveLoadRoundTripContinuesIdentically) {
  torch::manual_seed(7);
  const torch::Tensor x = torch::randn({6, 3});
  const torch::Tensor target = torch::randn({6, 2});
  torch::Tensor w = torch::randn({3, 2}).requires_grad_();
  torch::Tensor b = torch::zeros({2}).requires_grad_();
  auto step = [&](Nadam& opt, torch::Tensor& w_, torch::Tensor& b_) {
    opt.zero_grad();
    (torch::matmul(x, w_) + b_ - target).pow(2).mean().backward();
    opt.step();
  };

  // Non-default options: the fresh optimiser must get them from the archive, not its own.
  const NadamOptions options = NadamOptions(0.01).beta2(0.99).schedule_decay(0.01);
  Nadam opt({w, b}, options);
  for (int i = 0; i < 5; ++i) step(opt, w, b);

  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("graspvs_nadam_test_" + std::to_string(getpid()) + ".pt");
  torch::save(opt, path.string());
  torch::Tensor w2 = w.detach().clone().requires_grad_();
  torch::Tensor b2 = b.detach().clone().requires_grad_();
  Nadam opt2({w2, b2});
  torch::load(opt2, path.string());
  std::filesystem::remove(path);

  EXPECT_TRUE(static_cast<const NadamOptions&>(opt2.param_groups()[0].options()) == options);
  auto state = [](const Nadam& o, const torch::Tensor& p) -> const NadamParamState& {
    return static_cast<const NadamParamState&>(
        *o.state().at(c10::guts::to_string(p.unsafeGetTensorImpl())));
  };
  EXPECT_TRUE(state(opt2, w2) == state(opt, w));
  EXPECT_TRUE(state(opt2, b2) == state(opt, b));
  EXPECT_EQ(state(opt2, w2).step(), 5);

  for (int i = 0; i < 5; ++i) {
    step(opt, w, b);
    step(opt2, w2, b2);
  }
  EXPECT_TRUE(torch::equal(w, w2));
  EXPECT_TRUE(torch::equal(b, b2));
  EXPECT_EQ(state(opt2, w2).step(), 10);
  EXPECT_EQ(state(opt2, b2).mu_product(), state(opt, b).mu_product());
}

// (d)
TEST(NadamTest, ValidateNamesTheViolatedConstraint) {
  EXPECT_EQ(NadamOptions().Validate(), "");
  EXPECT_EQ(NadamOptions(0).Validate(), "lr must be > 0 (got 0)");
  EXPECT_EQ(NadamOptions(-0.5).Validate(), "lr must be > 0 (got -0.5)");
  EXPECT_EQ(NadamOptions(std::nan("")).Validate(), "lr must be > 0 (got nan)");
  EXPECT_EQ(NadamOptions().beta1(1).Validate(), "beta1 must be in [0, 1) (got 1)");
  EXPECT_EQ(NadamOptions().beta2(-0.1).Validate(), "beta2 must be in [0, 1) (got -0.1)");
  EXPECT_EQ(NadamOptions().eps(0).Validate(), "eps must be > 0 (got 0)");
  EXPECT_EQ(NadamOptions().schedule_decay(-1).Validate(), "schedule_decay must be >= 0 (got -1)");

  torch::Tensor p = torch::zeros({2}, torch::requires_grad());
  try {
    Nadam opt({p}, NadamOptions(0));
    FAIL() << "no exception for lr = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "lr must be > 0 (got 0)");
  }
  // A group's own options are checked too, not only the defaults.
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(std::vector<torch::Tensor>{p}, std::make_unique<NadamOptions>(-1));
  EXPECT_THROW(Nadam(std::move(groups)), std::invalid_argument);
}

}  // namespace
}  // namespace graspvs
