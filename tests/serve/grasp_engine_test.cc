#include "graspvs/serve/grasp_engine.h"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "graspvs/models/grasp_net.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/models/tensor_io.h"
#include "graspvs/serve/grasp_predictor_internal.h"

namespace graspvs {

// Readable parameter names in gtest's output.
static std::string Name(const GraspEngineOptions& o) {
  using W = GraspEngineOptions::Winograd;
  if (!o.onednn) return "aten";
  return o.winograd == W::kAuto ? "onednn_timed" : o.winograd == W::kOn ? "onednn_winograd" : "onednn_direct";
}
static void PrintTo(const GraspEngineOptions& o, std::ostream* os) { *os << Name(o); }
static void PrintTo(ConvPath p, std::ostream* os) { *os << ToString(p); }

namespace {

#if !defined(GRASPVS_WITH_ONEDNN)
#error "tests/CMakeLists.txt defines GRASPVS_WITH_ONEDNN (1 or 0)"
#endif

// The path a configuration must take in this build: oneDNN primitives when the build has oneDNN
// and the options ask for it, else LibTorch's prepacked convolutions. A oneDNN plan that cannot be
// built falls back to LibTorch with only a log line (same results, ~25% slower): this catches it.
ConvPath ExpectedPath(const GraspEngineOptions& o) {
  return o.onednn && GRASPVS_WITH_ONEDNN ? ConvPath::kOneDnn : ConvPath::kLibTorchPrepacked;
}

constexpr double kTol = 1e-4;  // absolute; the outputs below are O(1)

// A GraspNet whose batch norms do something: running statistics and affine parameters set
// explicitly (far from the 0/1 defaults), then eval(). The output layer is scaled so that the
// five outputs are O(1) rather than O(0.01), which makes the absolute tolerance meaningful.
GraspNet RandomisedModel(uint64_t seed) {
  torch::manual_seed(seed);
  GraspNet model;
  torch::NoGradGuard no_grad;
  for (auto* bn : {&model->trunk->bn1, &model->trunk->bn2, &model->trunk->bn3}) {
    (*bn)->running_mean.uniform_(-0.5, 0.5);
    (*bn)->running_var.uniform_(0.3, 3.0);
    (*bn)->weight.uniform_(0.5, 1.5);
    (*bn)->bias.uniform_(-0.3, 0.3);
  }
  model->head->out->weight.mul_(40);
  model->eval();
  return model;
}

// Random NHWC floats viewed as [n, 3, side, side] channels-last, as the predictor feeds them.
struct Input {
  std::vector<float> nhwc;
  torch::Tensor x;
};
Input RandomInput(int n, int side = 224) {
  Input in;
  const torch::Tensor r = torch::randn({n, side, side, 3});
  in.nhwc.assign(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
  in.x = InputTensor(in.nhwc.data(), n, side, side);
  return in;
}

double MaxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

class GraspEngineTest : public ::testing::TestWithParam<GraspEngineOptions> {};

// Every path (fast one and fallbacks) is the one asked for and equals the plain eval-mode
// module at batch 1 and 3.
TEST_P(GraspEngineTest, MatchesPlainModelInEvalMode) {
  GraspNet model = RandomisedModel(7);
  const auto fast = CompileGraspNet(model, GetParam());
  for (int n : {1, 3}) {
    const EngineDescription path = DescribeGraspEngine(model, GetParam(), n, 224);
    RecordProperty("path_batch" + std::to_string(n), path.text);
    ASSERT_EQ(path.paths.size(), 1u) << path.text;
    EXPECT_EQ(path.paths[0], ExpectedPath(GetParam())) << "batch " << n << ": " << path.text;
    const Input in = RandomInput(n);
    ASSERT_TRUE(in.x.is_contiguous(torch::MemoryFormat::ChannelsLast));
    torch::Tensor ref;
    {
      torch::NoGradGuard no_grad;
      ref = model->forward(in.x);
    }
    const torch::Tensor y = fast(in.x);
    ASSERT_EQ(y.sizes(), ref.sizes());
    EXPECT_GT(ref.abs().max().item<double>(), 0.3) << "outputs too small for the tolerance to mean much";
    const double err = MaxAbsDiff(y, ref);
    std::ostringstream e;
    e << std::scientific << std::setprecision(2) << err << " (max |output| " << ref.abs().max().item<double>() << ")";
    RecordProperty("max_abs_error_batch" + std::to_string(n), e.str());
    EXPECT_LT(err, kTol) << "batch " << n << ", " << Name(GetParam());
    // The cached per-shape state gives the same answer again.
    EXPECT_EQ(MaxAbsDiff(fast(in.x), y), 0.0);
  }
}

using Winograd = GraspEngineOptions::Winograd;
INSTANTIATE_TEST_SUITE_P(AllPaths, GraspEngineTest,
                         ::testing::Values(GraspEngineOptions{true, Winograd::kAuto},
                                           GraspEngineOptions{true, Winograd::kOn},
                                           GraspEngineOptions{true, Winograd::kOff},
                                           GraspEngineOptions{false, Winograd::kAuto}),
                         [](const auto& info) { return Name(info.param); });

TEST(GraspEngine, AcceptsContiguousNchwInput) {
  GraspNet model = RandomisedModel(3);
  const auto fast = CompileGraspNet(model);
  const torch::Tensor x = torch::randn({2, 3, 224, 224});  // plain NCHW
  torch::NoGradGuard no_grad;
  EXPECT_LT(MaxAbsDiff(fast(x), model->forward(x)), kTol);
}

TEST(GraspEngine, SnapshotsTheWeights) {
  GraspNet model = RandomisedModel(5);
  const auto fast = CompileGraspNet(model);
  const Input in = RandomInput(1);
  const torch::Tensor before = fast(in.x);
  {
    torch::NoGradGuard no_grad;
    model->trunk->conv2->weight.mul_(2);
    model->trunk->bn2->running_var.mul_(4);
  }
  EXPECT_EQ(MaxAbsDiff(fast(in.x), before), 0.0);
}

// One compiled function called from two threads at once (calls are serialised inside).
TEST(GraspEngine, ConcurrentCallsAgree) {
  GraspNet model = RandomisedModel(11);
  const auto fast = CompileGraspNet(model);
  const Input in = RandomInput(1);
  const torch::Tensor expected = fast(in.x);
  std::atomic<int> mismatches{0};
  auto work = [&] {
    for (int i = 0; i < 10; ++i)
      if (MaxAbsDiff(fast(in.x), expected) != 0.0) ++mismatches;
  };
  std::thread a(work), b(work);
  a.join();
  b.join();
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(GraspEngine, RejectsInputsTheModelDoesNotTake) {
  GraspNet model = RandomisedModel(1);
  const auto fast = CompileGraspNet(model);
  EXPECT_THROW(fast(torch::randn({1, 4, 224, 224})), c10::Error);  // channels
  EXPECT_THROW(fast(torch::randn({1, 3, 200, 200})), c10::Error);  // flatten size
}

// One oneDNN in the process: the libdnnl.so.2 that LibTorch loads is the one the fast path calls
// (CMakeLists.txt compares the files at configure time; this looks at the running process).
TEST(GraspEngine, OneOneDnnInTheProcess) {
  const EngineDescription path = DescribeGraspEngine(RandomisedModel(2), {}, 1, 224);
  std::set<std::string> loaded;  // mapped files named libdnnl* (the kernel gives resolved paths)
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    const size_t slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string file = line.substr(slash);
    if (file.compare(file.rfind('/') + 1, 7, "libdnnl") == 0) loaded.insert(file);
  }
  ASSERT_EQ(loaded.size(), 1u) << "oneDNN libraries mapped: " << ::testing::PrintToString(loaded);
  // And the process's dnnl_* symbols are that file's (not a copy inside another library).
  Dl_info info{};
  void* const version = dlsym(RTLD_DEFAULT, "dnnl_version");
  ASSERT_NE(version, nullptr);
  ASSERT_NE(dladdr(version, &info), 0);
  EXPECT_EQ(std::filesystem::canonical(info.dli_fname).string(), *loaded.begin()) << info.dli_fname;
  if (GRASPVS_WITH_ONEDNN) {
    EXPECT_EQ(path.paths.at(0), ConvPath::kOneDnn) << path.text;
  }
}

// grasp_fcn (the shipped recipe's network: 6 x 6 cells of three anchors, the 12 x 12 grid
// without the trunk's last pool, and 6 x 6 with a head of two 3x3 convolutions of 64 channels) on
// every path equals its eval-mode module at batch 1 and 3.
TEST(GraspEngine, TheCellsNetworkMatchesItsModule) {
  for (int cells : {36, 144, -36}) {
    ModelOptions o;
    o.name = "grasp_fcn";
    o.angle = "sincos";
    if (cells < 0) {
      cells = -cells;
      o.head_layers = 2;
      o.head_channels = 64;
    }
    o.hypotheses = cells;
    o.angle_anchors = 3;
    torch::manual_seed(5);
    GraspNet model = GraspModels().Build("grasp_fcn", o);
    {
      torch::NoGradGuard no_grad;
      for (auto* bn : {&model->trunk->bn1, &model->trunk->bn2, &model->trunk->bn3}) {
        (*bn)->running_mean.uniform_(-0.5, 0.5);
        (*bn)->running_var.uniform_(0.3, 3.0);
      }
      model->cell_out->weight.mul_(20);  // outputs of order 1
    }
    model->eval();
    for (const GraspEngineOptions& opt : {GraspEngineOptions{true, Winograd::kAuto}, GraspEngineOptions{false, Winograd::kAuto}}) {
      const auto fast = CompileGraspNet(model, opt);
      for (int n : {1, 3}) {
        const Input in = RandomInput(n);
        torch::Tensor ref;
        {
          torch::NoGradGuard no_grad;
          ref = model->forward(in.x);
        }
        const torch::Tensor y = fast(in.x);
        ASSERT_EQ(y.sizes(), ref.sizes()) << cells;
        EXPECT_EQ(y.size(1), cells * 3 * 7);
        EXPECT_GT(ref.abs().max().item<double>(), 0.3);
        EXPECT_LT(MaxAbsDiff(y, ref), kTol) << cells << " cells, batch " << n << ", " << Name(opt);
      }
      EXPECT_EQ(DescribeGraspEngine(model, opt, 1, 224).paths.at(0), ExpectedPath(opt)) << cells;
    }
  }
}

// The predictor's fast path is wired to the engine and agrees with its plain path.
TEST(GraspEngine, PredictorFastPathMatchesPlainPath) {
  GraspPredictor plain = GraspPredictor::Untrained(false);
  GraspPredictor fast = GraspPredictor::Untrained(true);
  const int side = plain.crop().out_size;
  const Input in = RandomInput(3, side);
  std::vector<float> a, b;
  plain.PredictInputs(in.nhwc.data(), 3, &a);
  fast.PredictInputs(in.nhwc.data(), 3, &b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], kTol) << i;
}

}  // namespace
}  // namespace graspvs
