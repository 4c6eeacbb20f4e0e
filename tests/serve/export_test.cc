#include "graspvs/serve/export.h"

#include <gtest/gtest.h>
#include <torch/csrc/jit/serialization/pickle.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/dnn.hpp>

#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/models/vs_nets.h"
#include "graspvs/serve/export_internal.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/train/checkpoint.h"
#include "test_util.h"
#include "torch_test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

using test::TempDir;

const std::vector<std::string> kModels = {"grasp_cnn", "grasp_fcn", "vs1", "vs2", "vs3", "vs4"};

bool IsGrasp(const std::string& name) { return name.rfind("grasp_", 0) == 0; }

// A checkpoint of `name` (VS models at 320x180, the recipe's size; grasp_fcn as
// configs/grasp_sample.yaml has it, 6 x 6 cells of three anchors, or `cells` 144; its head two
// 3x3 convolutions of 64 channels, so the exporters walk more than the first) with seeded
// weights, batch norms far from the identity and outputs of order 1, saved as the trainer saves one.
std::string MakeCheckpoint(const TempDir& t, const std::string& name, int cells = 36) {
  const std::string yaml =
      name == "grasp_cnn"   ? "model: {angle: sincos}\npredict: {rotations: 4, mirror: true}\n"
      : name == "grasp_fcn" ? "model: {name: grasp_fcn, angle: sincos, hypotheses: " + std::to_string(cells) +
                                  ", angle_anchors: 3, head_layers: 2, head_channels: 64}\ntrain: {hypothesis_assign: cell}\n"
                            : "model: {name: " + name + ", width: 320, height: 180}\n";
  const Config cfg = Config::FromYaml(yaml, "test");
  torch::manual_seed(7);
  std::shared_ptr<torch::nn::Module> model;
  if (IsGrasp(name)) {
    const GraspTrainConfig g = ReadGraspConfig(cfg);
    model = GraspModels().Build(g.model.name, g.model).ptr();
  } else {
    const VsTrainConfig v = ReadVsTrainConfig(cfg);
    model = VsModels().Build(v.model_name, v.model);
  }
  test::RandomiseForComparison(*model);
  torch::optim::SGD optimizer(model->parameters(), 0.1);
  const std::string path = t / (name + std::to_string(cells) + ".ckpt.pt");
  SaveCheckpoint(path, *model, optimizer, TrainState{}, cfg.Dump());
  return path;
}

std::vector<torch::Tensor> RandomInputs(const ExportModel& m, int batch) {
  std::vector<torch::Tensor> in;
  for (const auto& i : m.meta.at("inputs")) {
    std::vector<int64_t> shape = i.at("shape").get<std::vector<int64_t>>();
    shape[0] = batch;
    in.push_back(torch::rand(shape) * 2 - 1);
  }
  return in;
}

torch::Tensor Forward(const ExportModel& m, const std::vector<torch::Tensor>& in) {
  torch::NoGradGuard no_grad;
  if (m.kind == "grasp") return dynamic_cast<GraspNetImpl&>(*m.module).forward(in[0]);
  return dynamic_cast<VsNetImpl&>(*m.module).forward(in[0], in[1]);
}

double MaxDiff(const torch::Tensor& a, const torch::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  return (a - b).abs().max().item<double>();
}

std::vector<char> ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(f), {});
}

class Export : public ::testing::TestWithParam<std::string> {};

// Every format of every model gives the module's output on the same inputs, to 1e-4: TorchScript
// in C++, OpenCV DNN on the ONNX file, and in Python (python/tests/check_exports.py) the twin on
// the weights file and torch.jit.load on the TorchScript file.
TEST_P(Export, EveryFormatGivesTheModulesOutput) {
  const std::string name = GetParam();
  TempDir t;
  const std::string ckpt = MakeCheckpoint(t, name);
  const ExportModel m = LoadExportModel(ckpt);
  EXPECT_EQ(m.name, name);
  torch::manual_seed(11);
  const std::vector<torch::Tensor> in = RandomInputs(m, 2);
  const torch::Tensor want = Forward(m, in);
  double fast_diff = 0;
  ASSERT_GT(want.abs().max().item<double>(), 0.5) << "outputs of order 1, so that 1e-4 means something";
  // What graspvs predict and the VS predictor run (the fast path: folded batch norm, oneDNN) is
  // the reference the exports are held to, through the module (the same to 1e-4).
  {
    std::vector<std::vector<float>> nhwc;
    for (const auto& x : in) {
      const torch::Tensor t = x.permute({0, 2, 3, 1}).contiguous();
      nhwc.emplace_back(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    }
    torch::Tensor fast;
    if (m.kind == "grasp") {
      std::vector<float> raw;
      GraspPredictor::FromCheckpoint(ckpt).PredictInputs(nhwc[0].data(), 2, &raw);
      fast = torch::from_blob(raw.data(), {2, want.size(1)}).clone();
    } else {
      const auto v = VsPredictor::FromCheckpoint(ckpt).PredictInputs(nhwc[0].data(), nhwc[1].data(), 2);
      const auto scale = m.meta.at("output").at("scale").get<std::vector<double>>();
      fast = torch::empty({2, 6});
      for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 6; ++a) fast[b][a] = v[b][a] * scale[a < 3 ? 0 : 1];
    }
    fast_diff = MaxDiff(fast, want);
    EXPECT_LT(fast_diff, 1e-4) << "graspvs's own predictor";
  }

  fs::create_directories(t / "out");
  const std::string base = t / ("out/" + name);
  const ExportResult w = ExportCheckpoint(ckpt, ExportFormat::kWeights, base + ".weights.pt");
  const ExportResult s = ExportCheckpoint(ckpt, ExportFormat::kTorchScript, base + ".torchscript.pt");
  const ExportResult o = ExportCheckpoint(ckpt, ExportFormat::kOnnx, base + ".onnx");
  for (const ExportResult* r : {&w, &s, &o}) {
    EXPECT_EQ(r->model, name);
    EXPECT_EQ(r->bytes, static_cast<int64_t>(fs::file_size(r->out)));
    EXPECT_GT(r->bytes, 4 * r->parameters) << r->format;            // the float32 weights
    EXPECT_LT(r->bytes, 4 * r->parameters + 400000) << r->format;  // and no optimiser state
  }

  // Weights: torch.load's format; the state dict is the module's, exactly.
  const c10::IValue file = torch::pickle_load(ReadBytes(w.out));
  const c10::impl::GenericDict d = file.toGenericDict();
  EXPECT_EQ(d.at("format").toStringRef(), "graspvs-weights-1");
  const c10::impl::GenericDict state = d.at("state_dict").toGenericDict();
  size_t n = 0;
  for (const auto& p : m.module->named_parameters()) {
    ASSERT_TRUE(state.contains(p.key())) << p.key();
    EXPECT_TRUE(torch::equal(state.at(p.key()).toTensor(), p.value())) << p.key();
    ++n;
  }
  for (const auto& b : m.module->named_buffers()) {
    ASSERT_TRUE(state.contains(b.key())) << b.key();
    EXPECT_TRUE(torch::equal(state.at(b.key()).toTensor(), b.value())) << b.key();
    ++n;
  }
  EXPECT_EQ(state.size(), n);
  const c10::impl::GenericDict meta = d.at("meta").toGenericDict();
  EXPECT_EQ(meta.at("model").toStringRef(), name);
  EXPECT_EQ(meta.at("kind").toStringRef(), IsGrasp(name) ? "grasp" : "vs");

  // TorchScript, loaded in C++.
  torch::jit::Module script = torch::jit::load(s.out);
  std::vector<c10::IValue> args(in.begin(), in.end());
  torch::Tensor got;
  {
    torch::NoGradGuard no_grad;
    got = script.forward(args).toTensor();
  }
  const double script_diff = MaxDiff(got, want);
  EXPECT_LT(script_diff, 1e-4) << "torchscript";

  // ONNX through OpenCV's DNN module, one input at a time (OpenCV takes batch 1 blobs here too).
  double onnx_diff = 0;
  cv::dnn::Net net = cv::dnn::readNetFromONNX(o.out);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  for (int b = 0; b < 2; ++b) {
    const std::vector<std::string> names = m.InputNames();
    std::vector<torch::Tensor> keep;
    for (size_t i = 0; i < names.size(); ++i) {
      keep.push_back(in[i].narrow(0, b, 1).contiguous());
      const std::vector<int> shape(keep.back().sizes().begin(), keep.back().sizes().end());
      net.setInput(cv::Mat(shape, CV_32F, keep.back().data_ptr<float>()), names[i]);
    }
    const cv::Mat out = net.forward(m.OutputName());
    ASSERT_EQ(static_cast<int64_t>(out.total()), want.size(1));
    const torch::Tensor dnn = torch::from_blob(const_cast<float*>(out.ptr<float>()), {1, want.size(1)}).clone();
    onnx_diff = std::max(onnx_diff, MaxDiff(dnn, want.narrow(0, b, 1)));
  }
  EXPECT_LT(onnx_diff, 1e-4) << "onnx";

  // Python: the twin on the weights file and torch.jit.load on the TorchScript file.
  c10::impl::GenericDict io(c10::StringType::get(), c10::AnyType::get());
  c10::impl::GenericList inputs(c10::TensorType::get());
  for (const auto& x : in) inputs.push_back(x);
  io.insert("inputs", inputs);
  io.insert("output", want);
  const std::vector<char> bytes = torch::pickle_save(io);
  std::ofstream(base + ".io.pt", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto py = test::RunCommand(std::string(GRASPVS_PYTHON) + " " + GRASPVS_SOURCE_DIR +
                                   "/python/tests/check_exports.py " + (t / "out"));
  ASSERT_EQ(py.exit_code, 0) << py.out << py.err;
  const nlohmann::json report = nlohmann::json::parse(py.out);
  EXPECT_LT(report.at("models").at(name).at("twin").get<double>(), 1e-4);
  EXPECT_LT(report.at("models").at(name).at("torchscript").get<double>(), 1e-4);
  // The figures docs/export.md quotes (largest |difference| on outputs of order 1).
  std::printf("%s: largest |difference| from the module: graspvs predictor %.2e, torchscript (C++) %.2e, onnx "
              "(OpenCV DNN) %.2e, python twin %.2e, torchscript (Python) %.2e\n", name.c_str(), fast_diff,
              script_diff, onnx_diff,
              report.at("models").at(name).at("twin").get<double>(),
              report.at("models").at(name).at("torchscript").get<double>());
  std::printf("%s: bytes weights %lld, torchscript %lld, onnx %lld, checkpoint %lld\n", name.c_str(),
              static_cast<long long>(w.bytes), static_cast<long long>(s.bytes), static_cast<long long>(o.bytes),
              static_cast<long long>(fs::file_size(ckpt)));
}

INSTANTIATE_TEST_SUITE_P(Models, Export, ::testing::ValuesIn(kModels));

// grasp_fcn on conv4's 12 x 12 map (model.hypotheses 144: no last pool in the trunk), through
// TorchScript and ONNX, against the module; its meta counts the rectangles the codec reads.
TEST(ExportFcn, TheFinerGridAndTheMetaOfItsCells) {
  TempDir t;
  const std::string ckpt = MakeCheckpoint(t, "grasp_fcn", 144);
  const ExportModel m = LoadExportModel(ckpt);
  EXPECT_EQ(m.meta.at("options").at("hypotheses"), 144);
  EXPECT_EQ(m.meta.at("options").at("angle_anchors"), 3);
  EXPECT_EQ(m.meta.at("options").at("head_layers"), 2);
  EXPECT_EQ(m.meta.at("options").at("head_channels"), 64);
  EXPECT_EQ(m.meta.at("output").at("hypotheses"), 432);              // 144 cells x 3 anchors
  EXPECT_EQ(m.meta.at("output").at("dims"), 432 * 7);                // 6 values and a score each
  torch::manual_seed(11);
  const torch::Tensor in = torch::rand({1, 3, 224, 224}) * 2 - 1;
  const torch::Tensor want = Forward(m, {in});
  ASSERT_EQ(want.size(1), 432 * 7);
  ASSERT_GT(want.abs().max().item<double>(), 0.5);
  fs::create_directories(t / "out");
  const ExportResult s = ExportCheckpoint(ckpt, ExportFormat::kTorchScript, t / "out/fine.torchscript.pt");
  const ExportResult o = ExportCheckpoint(ckpt, ExportFormat::kOnnx, t / "out/fine.onnx");
  torch::jit::Module script = torch::jit::load(s.out);
  torch::Tensor got;
  {
    torch::NoGradGuard no_grad;
    got = script.forward({in}).toTensor();
  }
  EXPECT_LT(MaxDiff(got, want), 1e-4) << "torchscript";
  cv::dnn::Net net = cv::dnn::readNetFromONNX(o.out);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  const torch::Tensor x = in.contiguous();
  net.setInput(cv::Mat(std::vector<int>{1, 3, 224, 224}, CV_32F, x.data_ptr<float>()), "image");
  const cv::Mat out = net.forward("grasp");
  ASSERT_EQ(static_cast<int64_t>(out.total()), want.size(1));
  EXPECT_LT(MaxDiff(torch::from_blob(const_cast<float*>(out.ptr<float>()), {1, want.size(1)}).clone(), want), 1e-4)
      << "onnx";
}

// The grasp CNN's meta says how to use its output: codec, window rule, test-time views.
TEST(ExportMeta, CarriesWhatPredictUses) {
  TempDir t;
  const ExportModel m = LoadExportModel(MakeCheckpoint(t, "grasp_cnn"));
  EXPECT_EQ(m.meta.at("inputs").at(0).at("shape"), nlohmann::json({1, 3, 224, 224}));
  EXPECT_EQ(m.meta.at("output").at("dims"), 6);
  EXPECT_EQ(m.meta.at("output").at("angle"), "sincos");
  EXPECT_EQ(m.meta.at("window").at("window"), 320);
  EXPECT_EQ(m.meta.at("predict").at("rotations"), 4);
  EXPECT_EQ(m.meta.at("predict").at("mirror"), true);
  EXPECT_DOUBLE_EQ(m.meta.at("normalisation").at("scale").get<double>(), 1 / 127.5);
  EXPECT_EQ(m.meta.at("graspvs_version"), GRASPVS_VERSION);
  const ExportModel v = LoadExportModel(MakeCheckpoint(t, "vs4"));
  EXPECT_EQ(v.InputNames(), (std::vector<std::string>{"desired", "current"}));
  EXPECT_EQ(v.meta.at("inputs").at(1).at("shape"), nlohmann::json({1, 3, 180, 320}));
  EXPECT_EQ(v.meta.at("options").at("corr_max_displacement"), 4);
  EXPECT_DOUBLE_EQ(v.meta.at("output").at("scale").at(0).get<double>(), 100);
}

// Bad input: one Error naming what is wrong, and no file (or temporary) left behind.
TEST(ExportErrors, NameTheProblemAndLeaveNothing) {
  TempDir t;
  const std::string ckpt = MakeCheckpoint(t, "grasp_cnn");
  fs::create_directories(t / "out");
  auto message = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(message([&] { ParseExportFormat("tflite"); }).find("--format must be weights, torchscript or onnx"),
            std::string::npos);
  EXPECT_NE(message([&] { ExportCheckpoint(t / "missing.pt", ExportFormat::kOnnx, t / "out/m.onnx"); })
                .find("no such checkpoint"),
            std::string::npos);
  EXPECT_NE(message([&] { ExportCheckpoint(ckpt, ExportFormat::kOnnx, t / "out"); }).find("is a folder"),
            std::string::npos);
  EXPECT_NE(message([&] { ExportCheckpoint(ckpt, ExportFormat::kOnnx, t / "nowhere/m.onnx"); }).find("does not exist"),
            std::string::npos);
  // A truncated checkpoint, and a file that is no checkpoint at all.
  const std::vector<char> bytes = ReadBytes(ckpt);
  std::ofstream(t / "cut.pt", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  EXPECT_NE(message([&] { ExportCheckpoint(t / "cut.pt", ExportFormat::kWeights, t / "out/m.pt"); }).find(t / "cut.pt"),
            std::string::npos);
  t.Write("foreign.pt", "not a checkpoint");
  EXPECT_NE(message([&] { ExportCheckpoint(t / "foreign.pt", ExportFormat::kTorchScript, t / "out/m.pt"); })
                .find("not a graspvs checkpoint"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(t / "out"));
}

}  // namespace
}  // namespace graspvs
