#include "graspvs/serve/export.h"

#include <torch/csrc/jit/serialization/pickle.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/models/checkpoint.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/models/vs_nets.h"
#include "graspvs/serve/export_internal.h"
#include "graspvs/serve/window.h"

namespace fs = std::filesystem;

namespace graspvs {

ExportFormat ParseExportFormat(const std::string& s) {
  if (s == "weights") return ExportFormat::kWeights;
  if (s == "torchscript") return ExportFormat::kTorchScript;
  if (s == "onnx") return ExportFormat::kOnnx;
  throw OptionError("--format must be weights, torchscript or onnx, got '" + s + "'");
}

std::string ExportFormatName(ExportFormat f) {
  switch (f) {
    case ExportFormat::kWeights: return "weights";
    case ExportFormat::kTorchScript: return "torchscript";
    case ExportFormat::kOnnx: return "onnx";
  }
  return "?";
}

std::vector<std::string> ExportModel::InputNames() const {
  std::vector<std::string> names;
  for (const auto& i : meta.at("inputs")) names.push_back(i.at("name").get<std::string>());
  return names;
}

std::string ExportModel::OutputName() const { return meta.at("output").at("name").get<std::string>(); }

namespace {

// ImageToInput (data/grasp_batches.h): RGB, value / 127.5 - 1.
nlohmann::json Normalisation() {
  return {{"channels", "RGB"}, {"scale", 1.0 / 127.5}, {"offset", -1.0}, {"layout", "NCHW float32"}};
}

nlohmann::json Input(const std::string& name, int64_t h, int64_t w) {
  return {{"name", name}, {"shape", {1, 3, h, w}}};
}

}  // namespace

ExportModel LoadExportModel(const std::string& path) {
  CheckpointFile file = OpenCheckpoint(path);  // opened once: config, step and weights
  const std::string yaml = CheckpointConfig(file);
  const Config cfg = Config::FromYaml(yaml, path + " (stored config)");
  ExportModel m;
  m.meta = {{"graspvs_version", GRASPVS_VERSION}, {"normalisation", Normalisation()}, {"config", yaml},
            {"checkpoint", {{"path", path}, {"step", file.meta.step}, {"epoch", file.meta.epoch}}}};
  if (IsVsConfig(cfg)) {
    const VsTrainConfig v = ReadVsTrainConfig(cfg);
    m.kind = "vs";
    m.name = v.model_name;
    m.module = VsModels().Build(v.model_name, v.model);
    m.meta["options"] = {{"width", v.model.width}, {"height", v.model.height}, {"dropout", v.model.dropout},
                         {"corr_max_displacement", v.model.corr_max_displacement},
                         {"corr_stride", v.model.corr_stride}, {"fine_grid", v.model.fine_grid}};
    m.meta["inputs"] = {Input("desired", v.model.height, v.model.width), Input("current", v.model.height, v.model.width)};
    m.meta["output"] = {{"name", "velocity"}, {"dims", 6}, {"scale", v.scale},
                        {"units", "output[0:3] / scale[0] = (vx, vy, vz) in m/s, output[3:6] / scale[1] = "
                                  "(wx, wy, wz) in rad/s: the camera velocity taking the current view to the "
                                  "desired one (lambda = 1), in the current camera frame"}};
  } else {
    const GraspTrainConfig g = ReadGraspConfig(cfg);
    m.kind = "grasp";
    m.name = g.model.name;
    m.module = GraspModels().Build(g.model.name, g.model).ptr();
    m.meta["options"] = {{"input_size", g.model.input_size}, {"dropout", g.model.dropout}, {"angle", g.model.angle},
                          {"hypotheses", g.model.hypotheses}, {"angle_anchors", g.model.angle_anchors},
                          {"head_channels", g.model.head_channels}, {"head_layers", g.model.head_layers}};
    m.meta["inputs"] = {Input("image", g.crop.out_size, g.crop.out_size)};
    m.meta["output"] = {{"name", "grasp"}, {"dims", g.codec.Outputs()}, {"angle", g.model.angle},
                        {"hypotheses", g.codec.hypotheses},  // the rectangles: grasp_fcn's cells x anchors
                        {"codec_size", g.crop.out_size},
                        {"units", "x' = (x - S/2) / (S/2), y' likewise, w' = w / (S/2), h' = h / (S/2), S = "
                                  "codec_size; theta: theta' = theta / (pi/2); sincos: cos 2 theta, sin 2 theta; with hypotheses K "
                                  "> 1: K such rectangles, then K scores, the top-scored rectangle is the answer"}};
    m.meta["window"] = {{"window", g.crop.window}, {"out_size", g.crop.out_size}, {"short_side", kCornellShortSide}};
    m.meta["predict"] = {{"rotations", g.predict.rotations}, {"mirror", g.predict.mirror}};
  }
  m.meta["kind"] = m.kind;
  m.meta["model"] = m.name;
  LoadCheckpointWeights(file, *m.module);
  m.module->eval();
  return m;
}

// ---- the walk over the layers -------------------------------------------------------------

namespace {

std::string Conv(NetWriter& w, const std::string& x, const torch::nn::Conv2d& c, const std::string& layer) {
  const auto* pad = c10::get_if<torch::ExpandingArray<2>>(&c->options.padding());
  if (!pad) throw Error("export: " + layer + ": only explicit padding is exported");
  return w.Conv(x, layer, static_cast<int>((*c->options.stride())[0]), static_cast<int>((**pad)[0]));
}

std::string Trunk(NetWriter& w, const ConvTrunkImpl& t, const std::string& p, std::string x) {
  x = w.MaxPool2(w.Relu(w.BatchNorm(Conv(w, x, t.conv1, p + ".conv1"), p + ".bn1", t.bn1->options.eps())));
  x = w.MaxPool2(w.Relu(w.BatchNorm(Conv(w, x, t.conv2, p + ".conv2"), p + ".bn2", t.bn2->options.eps())));
  x = w.Relu(w.BatchNorm(Conv(w, x, t.conv3, p + ".conv3"), p + ".bn3", t.bn3->options.eps()));
  if (t.pool_after_conv3()) x = w.MaxPool2(x);
  if (!t.conv4) return x;
  x = w.Relu(Conv(w, x, t.conv4, p + ".conv4"));
  return t.last_pool() ? w.MaxPool2(x) : x;
}

// Dropout is the identity in eval mode: an exported network has none.
std::string Head(NetWriter& w, const std::string& p, std::string x) {
  x = w.Relu(w.Linear(x, p + ".fc1"));
  x = w.Relu(w.Linear(x, p + ".fc2"));
  return w.Linear(x, p + ".out");
}

std::string Decoder(NetWriter& w, const VsDecoderImpl& d, const std::string& p, std::string x) {
  x = w.MaxPool2(w.Relu(Conv(w, x, d.conv4, p + ".conv4")));
  return Head(w, p + ".head", w.Flatten(x));
}

}  // namespace

std::string WriteNet(const ExportModel& m, const std::vector<std::string>& in, NetWriter& w) {
  const torch::nn::Module* mod = m.module.get();
  if (const auto* g = dynamic_cast<const GraspNetImpl*>(mod)) {
    const std::string features = Trunk(w, *g->trunk, "trunk", in.at(0));
    if (g->head) return Head(w, "head", w.Flatten(features));
    // grasp_fcn: the cells' head, then GraspNetImpl::CellsForward's layout.
    std::string x = features;
    for (size_t i = 0; i < g->cell_convs.size(); ++i)
      x = w.Relu(Conv(w, x, g->cell_convs[i], GraspNetImpl::CellConvName(i)));
    const std::string conv = Conv(w, x, g->cell_out, "cell_out");
    const int64_t grid = g->trunk->OutputSide(m.meta.at("options").at("input_size").get<int64_t>());
    const int64_t anchors = g->anchors(), dims = g->cell_out->options.out_channels() / anchors - 1;
    return w.Cells(conv, grid, anchors, dims);
  }
  if (const auto* v = dynamic_cast<const VsDirectImpl*>(mod))
    return Head(w, "head", w.Flatten(Trunk(w, *v->trunk, "trunk", w.Concat({in.at(0), in.at(1)}))));
  if (const auto* v = dynamic_cast<const VsSharedEncoderImpl*>(mod)) {
    const std::string f = Trunk(w, *v->encoder, "encoder", w.Concat({in.at(0), in.at(1)}));
    return w.Concat({Decoder(w, *v->linear, "linear", f), Decoder(w, *v->angular, "angular", f)});
  }
  if (const auto* v = dynamic_cast<const VsTwoEncoderImpl*>(mod)) {
    const std::string fd = Trunk(w, *v->encoder_desired, "encoder_desired", in.at(0));
    const std::string fc = Trunk(w, *v->encoder_current, "encoder_current", in.at(1));
    return Decoder(w, *v->decoder, "decoder", w.Concat({fd, fc}));
  }
  if (const auto* v = dynamic_cast<const VsCorrelationImpl*>(mod)) {
    const std::string fd = Trunk(w, *v->encoder_desired, "encoder_desired", in.at(0));
    const std::string fc = Trunk(w, *v->encoder_current, "encoder_current", in.at(1));
    const auto& o = m.meta.at("options");
    const int64_t fh = TrunkOutputSide(o.at("height").get<int64_t>(), true, false);
    const int64_t fw = TrunkOutputSide(o.at("width").get<int64_t>(), true, false);
    const CorrelationOptions& c = v->correlation->options();
    const std::string corr = w.Correlation(fd, fc, c.max_displacement, c.stride, fh, fw,
                                           v->encoder_desired->OutputChannels());
    return Decoder(w, *v->decoder, "decoder", corr);
  }
  throw Error("export: model " + m.name + " is not one the exporter knows");
}

// ---- weights: torch.load's format ----------------------------------------------------------

namespace {

c10::IValue ToIValue(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      c10::impl::GenericDict d(c10::StringType::get(), c10::AnyType::get());
      for (const auto& [k, v] : j.items()) d.insert(k, ToIValue(v));
      return d;
    }
    case nlohmann::json::value_t::array: {
      c10::impl::GenericList l(c10::AnyType::get());
      for (const auto& v : j) l.push_back(ToIValue(v));
      return l;
    }
    case nlohmann::json::value_t::string: return j.get<std::string>();
    case nlohmann::json::value_t::boolean: return j.get<bool>();
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return j.get<int64_t>();
    case nlohmann::json::value_t::number_float: return j.get<double>();
    default: return c10::IValue();
  }
}

void WriteBytes(const std::string& path, const char* data, size_t n) {
  std::ofstream f(path, std::ios::binary);
  f.write(data, static_cast<std::streamsize>(n));
  f.close();
  if (!f) throw Error(path + ": cannot write");
}

}  // namespace

void WriteWeightsFile(const ExportModel& m, const std::string& path) {
  c10::Dict<std::string, torch::Tensor> state;
  for (const auto& p : m.module->named_parameters()) state.insert(p.key(), p.value().detach().contiguous());
  for (const auto& b : m.module->named_buffers()) state.insert(b.key(), b.value().detach().contiguous());
  c10::impl::GenericDict file(c10::StringType::get(), c10::AnyType::get());
  file.insert("format", std::string("graspvs-weights-1"));
  file.insert("state_dict", state);
  file.insert("meta", ToIValue(m.meta));
  const std::vector<char> bytes = torch::pickle_save(file);
  WriteBytes(path, bytes.data(), bytes.size());
}

// ---- TorchScript ---------------------------------------------------------------------------

namespace {

// The module tree of a LibTorch nn::Module as script modules holding the same parameters and
// buffers under the same names, so that state_dict() keys agree with the weights file's.
torch::jit::Module ScriptTree(const torch::nn::Module& m, const std::string& type, const std::shared_ptr<torch::jit::CompilationUnit>& cu) {
  torch::jit::Module s(c10::QualifiedName("__torch__.graspvs." + type), cu);
  for (const auto& p : m.named_parameters(/*recurse=*/false)) s.register_parameter(p.key(), p.value().detach().clone(), false);
  for (const auto& b : m.named_buffers(/*recurse=*/false)) s.register_buffer(b.key(), b.value().detach().clone());
  for (const auto& c : m.named_children()) s.register_module(c.key(), ScriptTree(*c.value(), type + "_" + c.key(), cu));
  return s;
}

class TorchScriptWriter : public NetWriter {
 public:
  std::string Conv(const std::string& x, const std::string& l, int stride, int padding) override {
    return Emit("torch.conv2d(" + x + ", self." + l + ".weight, self." + l + ".bias, [" + Pair(stride) + "], [" +
                Pair(padding) + "])");
  }
  std::string BatchNorm(const std::string& x, const std::string& l, double eps) override {
    std::ostringstream e;
    e.precision(17);
    e << eps;
    return Emit("torch.batch_norm(" + x + ", self." + l + ".weight, self." + l + ".bias, self." + l +
                ".running_mean, self." + l + ".running_var, False, 0.1, " + e.str() + ", False)");
  }
  std::string Relu(const std::string& x) override { return Emit("torch.relu(" + x + ")"); }
  std::string MaxPool2(const std::string& x) override { return Emit("torch.max_pool2d(" + x + ", [2, 2], [2, 2])"); }
  std::string Flatten(const std::string& x) override { return Emit("torch.flatten(" + x + ", 1)"); }
  std::string Linear(const std::string& x, const std::string& l) override {
    return Emit("torch.linear(" + x + ", self." + l + ".weight, self." + l + ".bias)");
  }
  std::string Concat(const std::vector<std::string>& xs) override {
    std::string list;
    for (const auto& x : xs) list += (list.empty() ? "" : ", ") + x;
    return Emit("torch.cat([" + list + "], 1)");
  }
  std::string Correlation(const std::string& f1, const std::string& f2, int d, int stride, int64_t, int64_t,
                          int64_t) override {
    const std::string ds = std::to_string(d), p = Emit("torch.constant_pad_nd(" + f2 + ", [" + ds + ", " + ds + ", " +
                                                       ds + ", " + ds + "], 0.0)");
    const std::string out = Fresh();
    body_ += "    " + out + "_list: List[Tensor] = []\n";
    body_ += "    for dy in range(-" + ds + ", " + ds + " + 1, " + std::to_string(stride) + "):\n";
    body_ += "        for dx in range(-" + ds + ", " + ds + " + 1, " + std::to_string(stride) + "):\n";
    body_ += "            " + out + "_list.append((" + f1 + " * " + p + "[:, :, " + ds + " + dy:" + ds + " + dy + " + f1 +
             ".size(2), " + ds + " + dx:" + ds + " + dx + " + f1 + ".size(3)]).mean(1))\n";
    body_ += "    " + out + " = torch.stack(" + out + "_list, 1)\n";
    return out;
  }
  // GraspNetImpl::CellsForward, statement for statement.
  std::string Cells(const std::string& x, int64_t grid, int64_t anchors, int64_t dims) override {
    const std::string G = std::to_string(grid), A = std::to_string(anchors), D = std::to_string(dims),
                      D1 = std::to_string(dims + 1), step = "(2.0 / " + G + ")";
    const std::string f = Emit(x + ".view([" + x + ".size(0), " + A + ", " + D1 + ", " + G + ", " + G + "])");
    const std::string middle = Emit("(torch.arange(" + G + ", dtype=" + f + ".dtype) + 0.5) * " + step + " - 1");
    const std::string cx = Emit(middle + ".view([1, 1, 1, " + G + "]) + " + f + ".select(2, 0) * " + step);
    const std::string cy = Emit(middle + ".view([1, 1, " + G + ", 1]) + " + f + ".select(2, 1) * " + step);
    const std::string rects = Emit("torch.cat([" + cx + ".unsqueeze(2), " + cy + ".unsqueeze(2), " + f + "[:, :, 2:" + D +
                                   "]], 2)");
    const std::string n = f + ".size(0)";
    return Emit("torch.cat([" + rects + ".permute([0, 3, 4, 1, 2]).reshape([" + n + ", " +
                std::to_string(grid * grid * anchors * dims) + "]), " + f + ".select(2, " + D +
                ").permute([0, 2, 3, 1]).reshape([" + n + ", " + std::to_string(grid * grid * anchors) + "])], 1)");
  }
  const std::string& body() const { return body_; }

 private:
  static std::string Pair(int v) { return std::to_string(v) + ", " + std::to_string(v); }
  std::string Fresh() { return "v" + std::to_string(n_++); }
  std::string Emit(const std::string& expr) {
    const std::string v = Fresh();
    body_ += "    " + v + " = " + expr + "\n";
    return v;
  }
  std::string body_;
  int n_ = 0;
};

}  // namespace

void WriteTorchScriptFile(const ExportModel& m, const std::string& path) {
  auto cu = std::make_shared<torch::jit::CompilationUnit>();
  const std::string type = m.kind == "grasp" ? "GraspNet" : "VsNet_" + m.name;
  torch::jit::Module s = ScriptTree(*m.module, type, cu);
  const std::vector<std::string> in = m.InputNames();
  TorchScriptWriter w;
  const std::string out = WriteNet(m, in, w);
  std::string args;
  for (const auto& i : in) args += ", " + i + ": Tensor";
  s.define("def forward(self" + args + ") -> Tensor:\n" + w.body() + "    return " + out + "\n");
  s.eval();
  s.save(path, {{"graspvs_meta.json", m.meta.dump()}});
}

// ---- the command ---------------------------------------------------------------------------

ExportResult ExportCheckpoint(const std::string& checkpoint_or_run, ExportFormat format, const std::string& out) {
  if (out.empty()) throw OptionError("--out: give the file to write");
  if (fs::is_directory(out)) throw Error(out + ": is a folder; give the file to write (e.g. " + out + "/model.onnx)");
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) throw Error(out + ": its folder " + parent.string() + " does not exist");
  const std::string path = ResolveCheckpoint(checkpoint_or_run);
  const ExportModel m = LoadExportModel(path);
  WriteAtomically(out, [&](const std::string& tmp) {
    switch (format) {
      case ExportFormat::kWeights: return WriteWeightsFile(m, tmp);
      case ExportFormat::kTorchScript: return WriteTorchScriptFile(m, tmp);
      case ExportFormat::kOnnx: return WriteOnnxFile(m, tmp);
    }
  });
  ExportResult r;
  r.out = out;
  r.format = ExportFormatName(format);
  r.kind = m.kind;
  r.model = m.name;
  r.bytes = static_cast<int64_t>(fs::file_size(out));
  r.parameters = CountTrainable(*m.module);
  r.meta = m.meta;
  return r;
}

}  // namespace graspvs
