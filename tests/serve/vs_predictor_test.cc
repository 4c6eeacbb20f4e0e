#include "graspvs/serve/vs_predictor.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "graspvs/common/error.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/models/vs_nets.h"
#include "graspvs/serve/vs_engine.h"
#include "graspvs/models/tensor_io.h"
#include "graspvs/serve/vs_predictor_internal.h"
#include "torch_test_util.h"

namespace graspvs {

static void PrintTo(ConvPath p, std::ostream* os) { *os << ToString(p); }

namespace {

const std::vector<std::string> kModels = {"vs1", "vs2", "vs3", "vs4"};

// A VS net whose batch norms and outputs are far from the defaults (RandomiseForComparison), in
// eval mode.
std::shared_ptr<VsNetImpl> RandomisedModel(const std::string& name, const VsNetOptions& o, uint64_t seed) {
  torch::manual_seed(seed);
  auto model = VsModels().Build(name, o);
  test::RandomiseForComparison(*model);
  model->eval();
  return model;
}

struct Pair {
  std::vector<float> desired, current;  // NHWC
  torch::Tensor d, c;                   // their channels-last NCHW views
};
// Blurred noise (structure at the features' scale) and the same picture moved a tenth of its width
// (64 px at 640) with a little noise of its own: a pair a correlation can tell from its swap.
Pair RandomPair(int n, int w, int h) {
  Pair p;
  torch::Tensor scene = torch::avg_pool2d(torch::rand({n, 3, h, w}) * 2 - 1, 9, 1, 4) * 3;
  const torch::Tensor a = scene.clamp(-1, 1).permute({0, 2, 3, 1}).contiguous();
  const torch::Tensor b = (torch::roll(a, {w / 10}, {2}) + 0.1 * torch::randn({n, h, w, 3})).clamp(-1, 1);
  p.desired.assign(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
  p.current.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
  p.d = InputTensor(p.desired.data(), n, h, w);
  p.c = InputTensor(p.current.data(), n, h, w);
  return p;
}

double MaxRelativeError(const torch::Tensor& y, const torch::Tensor& ref) {
  return ((y - ref).abs().max() / ref.abs().max()).item<double>();
}

struct Case {
  std::string model;
  int width, height;
  bool onednn;
};
std::string Name(const Case& k) {
  return k.model + "_" + std::to_string(k.width) + "x" + std::to_string(k.height) + (k.onednn ? "" : "_aten");
}
std::string CaseName(const ::testing::TestParamInfo<Case>& info) { return Name(info.param); }
void PrintTo(const Case& k, std::ostream* os) { *os << Name(k); }

#if !defined(GRASPVS_WITH_ONEDNN)
#error "tests/CMakeLists.txt defines GRASPVS_WITH_ONEDNN (1 or 0)"
#endif

// The path every chain of a case must take in this build: oneDNN primitives when the build has
// oneDNN and the case asks for it, else LibTorch's prepacked convolutions. A oneDNN plan that
// cannot be built falls back to LibTorch with only a log line (same results, slower): this
// catches it.
ConvPath ExpectedPath(const Case& k) {
  return k.onednn && GRASPVS_WITH_ONEDNN ? ConvPath::kOneDnn : ConvPath::kLibTorchPrepacked;
}
// Convolution chains per model: vs1 one trunk; vs2 the encoder and the merged conv4s; vs3, vs4
// two encoders and conv4.
size_t ChainCount(const std::string& model) { return model == "vs1" ? 1 : model == "vs2" ? 2 : 3; }

std::string Scientific(double x) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(2) << x;
  return s.str();
}

class VsPredictorFastPath : public ::testing::TestWithParam<Case> {};

// The fast path takes the path asked for and equals the plain eval-mode module, at batch 1 and 2.
TEST_P(VsPredictorFastPath, MatchesPlainModuleInEvalMode) {
  const Case& k = GetParam();
  VsNetOptions o;
  o.width = k.width;
  o.height = k.height;
  auto model = RandomisedModel(k.model, o, 7);
  EngineOptions e;
  e.onednn = k.onednn;
  const auto fast = CompileVsNet(model, e);
  for (int n : {1, 2}) {
    const EngineDescription path = DescribeVsEngine(model, e, n, k.width, k.height);
    RecordProperty("path_batch" + std::to_string(n), path.text);
    ASSERT_EQ(path.paths.size(), ChainCount(k.model)) << path.text;
    for (size_t i = 0; i < path.paths.size(); ++i)
      EXPECT_EQ(path.paths[i], ExpectedPath(k)) << "batch " << n << ", chain " << i << ": " << path.text;
    const Pair p = RandomPair(n, k.width, k.height);
    torch::Tensor ref;
    {
      torch::NoGradGuard no_grad;
      ref = model->forward(p.d, p.c);
    }
    const torch::Tensor y = fast(p.d, p.c);
    ASSERT_EQ(y.sizes(), ref.sizes());
    EXPECT_GT(ref.abs().max().item<double>(), 0.3) << "outputs too small for the tolerance to mean much";
    const double err = MaxRelativeError(y, ref);
    RecordProperty("max_rel_error_batch" + std::to_string(n), Scientific(err));
    EXPECT_LT(err, 1e-4) << "batch " << n;
    EXPECT_EQ((fast(p.d, p.c) - y).abs().max().item<double>(), 0.0);  // cached plans: same answer
    // Untrained nets answer nearly the same for every input (their outputs are mostly biases:
    // for vs4 the swap moves them by ~1e-4 of their size), so the tolerance above says little
    // about the input-dependent part. Compare that part itself: how the output changes when the
    // pair is swapped, fast path against module, relative to the change. A swapped pair inside
    // the engine would give -1x the change; a miswired stage, an O(1) error.
    torch::Tensor swapped;
    {
      torch::NoGradGuard no_grad;
      swapped = model->forward(p.c, p.d);
    }
    const torch::Tensor change = ref - swapped, fast_change = y - fast(p.c, p.d);
    ASSERT_GT(change.abs().max().item<double>(), 0.0);
    const double change_err = MaxRelativeError(fast_change, change);
    RecordProperty("swap_change_rel_error_batch" + std::to_string(n), Scientific(change_err));
    EXPECT_LT(change_err, 1e-2) << "batch " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(
    VsPredictor, VsPredictorFastPath,  // names "VsPredictor/VsPredictorFastPath.*", within VsPredictor*
    ::testing::Values(Case{"vs1", 640, 360, true}, Case{"vs2", 640, 360, true}, Case{"vs3", 640, 360, true},
                      Case{"vs4", 640, 360, true}, Case{"vs1", 320, 180, true}, Case{"vs2", 320, 180, true},
                      Case{"vs3", 320, 180, true}, Case{"vs4", 320, 180, true}, Case{"vs1", 320, 180, false},
                      Case{"vs2", 320, 180, false}, Case{"vs3", 320, 180, false}, Case{"vs4", 320, 180, false}),
    CaseName);

// Model 4 with other correlation settings (the engine reads them from the module).
TEST(VsPredictor, Model4OtherCorrelationSettings) {
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  o.corr_max_displacement = 3;
  o.corr_stride = 1;
  auto model = RandomisedModel("vs4", o, 9);
  const auto fast = CompileVsNet(model);
  const Pair p = RandomPair(1, 320, 180);
  torch::NoGradGuard no_grad;
  EXPECT_LT(MaxRelativeError(fast(p.d, p.c), model->forward(p.d, p.c)), 1e-4);
}

// Model 1 without the pool after conv3 (model.fine_grid): the engine reads the trunk's pools.
TEST(VsPredictor, Model1FineGrid) {
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  o.fine_grid = true;
  auto model = RandomisedModel("vs1", o, 11);
  const auto fast = CompileVsNet(model);
  const Pair p = RandomPair(2, 320, 180);
  torch::NoGradGuard no_grad;
  const torch::Tensor ref = model->forward(p.d, p.c);
  EXPECT_GT(ref.abs().max().item<double>(), 0.3);
  EXPECT_LT(MaxRelativeError(fast(p.d, p.c), ref), 1e-4);
}

TEST(VsPredictor, PredictorFastAndPlainAgree) {
  for (const std::string& name : kModels) {
    SCOPED_TRACE(name);
    VsPredictor fast = VsPredictor::Untrained(name);
    VsPredictor plain = VsPredictor::Untrained(name, {}, false);
    EXPECT_EQ(fast.name(), name);
    EXPECT_EQ(fast.options().width, 640);
    EXPECT_TRUE(fast.checkpoint().empty());
    const Pair p = RandomPair(2, 640, 360);
    const auto a = fast.PredictInputs(p.desired.data(), p.current.data(), 2);
    const auto b = plain.PredictInputs(p.desired.data(), p.current.data(), 2);
    ASSERT_EQ(a.size(), 2u);
    double scale = 0;
    for (const auto& v : b)
      for (double x : v) scale = std::max(scale, std::abs(x));
    ASSERT_GT(scale, 0);
    for (size_t i = 0; i < 2; ++i)
      for (int j = 0; j < 6; ++j) EXPECT_NEAR(a[i][j], b[i][j], 1e-4 * scale) << i << " " << j;
  }
}

cv::Mat NoiseImage(int w, int h, int seed) {
  cv::Mat im(h, w, CV_8UC3);
  cv::theRNG().state = seed;
  cv::randu(im, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(im, im, cv::Size(0, 0), 3);  // some structure at the features' scale
  return im;
}

// Images of any size are resized (INTER_AREA) to the model's input; at that size they go in as they are.
TEST(VsPredictor, PredictTakesImagesOfAnySize) {
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  VsPredictor vs = VsPredictor::Untrained("vs3", o);
  const cv::Mat d = NoiseImage(320, 180, 1), c = NoiseImage(320, 180, 2);
  std::vector<float> din(320 * 180 * 3), cin(320 * 180 * 3);
  ImageToInput(d, din.data());
  ImageToInput(c, cin.data());
  const auto direct = vs.PredictInputs(din.data(), cin.data(), 1)[0];
  const auto same = vs.Predict(d, c);
  for (int j = 0; j < 6; ++j) EXPECT_EQ(same[j], direct[j]);
  // A 1280x720 pair and a 500x300 one: the same as resizing them first.
  const cv::Mat big_d = NoiseImage(1280, 720, 3), odd_c = NoiseImage(500, 300, 4);
  cv::Mat small_d, small_c;
  cv::resize(big_d, small_d, cv::Size(320, 180), 0, 0, cv::INTER_AREA);
  cv::resize(odd_c, small_c, cv::Size(320, 180), 0, 0, cv::INTER_AREA);
  const auto mixed = vs.Predict(big_d, odd_c);
  const auto resized = vs.Predict(small_d, small_c);
  for (int j = 0; j < 6; ++j) {
    EXPECT_TRUE(std::isfinite(mixed[j]));
    EXPECT_EQ(mixed[j], resized[j]);
  }
  EXPECT_NE(mixed, direct);
  EXPECT_THROW(vs.Predict(cv::Mat(), c), Error);
  EXPECT_THROW(vs.Predict(d, cv::Mat(180, 320, CV_8UC1, cv::Scalar(0))), Error);
}

TEST(VsPredictor, UntrainedIsReproducible) {
  const Pair p = RandomPair(1, 320, 180);
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  const auto a = VsPredictor::Untrained("vs4", o).PredictInputs(p.desired.data(), p.current.data(), 1);
  const auto b = VsPredictor::Untrained("vs4", o).PredictInputs(p.desired.data(), p.current.data(), 1);
  // The same weights give the same answer bit for bit: the fast path's Winograd-or-direct choice
  // is a rule of the thread count, not a timing race that load could flip.
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(a[0][i], b[0][i]) << i;
  EXPECT_THROW(VsPredictor::Untrained("vs9"), OptionError);
}

TEST(VsPredictor, RejectsInputsTheModelDoesNotTake) {
  auto model = VsModels().Build("vs1", VsNetOptions{});
  const auto fast = CompileVsNet(model);
  EXPECT_THROW(fast(torch::randn({1, 3, 360, 640}), torch::randn({1, 3, 180, 320})), c10::Error);  // pair
  EXPECT_THROW(fast(torch::randn({1, 4, 360, 640}), torch::randn({1, 4, 360, 640})), c10::Error);  // channels
  EXPECT_THROW(fast(torch::randn({1, 3, 180, 320}), torch::randn({1, 3, 180, 320})), c10::Error);  // head size
}

TEST(VsPredictor, MedianLatency) {
  VsNetOptions o;
  o.width = 320;
  o.height = 180;
  VsPredictor vs = VsPredictor::Untrained("vs2", o);
  const double ms = vs.MedianLatencyMs(5);
  EXPECT_GT(ms, 0.0);
  EXPECT_LT(ms, 1000.0);
}

}  // namespace
}  // namespace graspvs
