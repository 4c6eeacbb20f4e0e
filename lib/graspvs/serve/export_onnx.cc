// The ONNX writer of export.h: the network's layers (WriteNet) as ONNX opset-11 nodes, its
// parameters as initializers under their module paths, built with Debian's libonnx (the one
// LibTorch links) and checked by onnx::checker before it is written.
#include <onnx/checker.h>
#include <onnx/onnx_pb.h>
#include <torch/torch.h>

#include <fstream>
#include <map>

#include "graspvs/common/error.h"
#include "graspvs/serve/export_internal.h"

namespace graspvs {

namespace {

constexpr int kOpset = 11;

class OnnxWriter : public NetWriter {
 public:
  OnnxWriter(const torch::nn::Module& m, onnx::GraphProto* g) : g_(g) {
    for (const auto& p : m.named_parameters()) params_[p.key()] = p.value().detach();
    for (const auto& b : m.named_buffers()) params_[b.key()] = b.value().detach();
  }

  std::string Conv(const std::string& x, const std::string& l, int stride, int padding) override {
    const torch::Tensor& w = Param(l + ".weight");
    onnx::NodeProto* n = Node("Conv", {x, l + ".weight", l + ".bias"});
    Ints(n, "kernel_shape", {w.size(2), w.size(3)});
    Ints(n, "strides", {stride, stride});
    Ints(n, "pads", {padding, padding, padding, padding});
    return n->output(0);
  }
  std::string BatchNorm(const std::string& x, const std::string& l, double eps) override {
    for (const char* s : {".weight", ".bias", ".running_mean", ".running_var"}) Param(l + s);
    onnx::NodeProto* n = Node("BatchNormalization", {x, l + ".weight", l + ".bias", l + ".running_mean", l + ".running_var"});
    Float(n, "epsilon", static_cast<float>(eps));
    return n->output(0);
  }
  std::string Relu(const std::string& x) override { return Node("Relu", {x})->output(0); }
  std::string MaxPool2(const std::string& x) override {
    onnx::NodeProto* n = Node("MaxPool", {x});
    Ints(n, "kernel_shape", {2, 2});
    Ints(n, "strides", {2, 2});
    return n->output(0);
  }
  std::string Flatten(const std::string& x) override {
    onnx::NodeProto* n = Node("Flatten", {x});
    Int(n, "axis", 1);
    return n->output(0);
  }
  std::string Linear(const std::string& x, const std::string& l) override {
    Param(l + ".weight");
    Param(l + ".bias");
    onnx::NodeProto* n = Node("Gemm", {x, l + ".weight", l + ".bias"});
    Int(n, "transB", 1);
    return n->output(0);
  }
  std::string Concat(const std::vector<std::string>& xs) override {
    onnx::NodeProto* n = Node("Concat", xs);
    Int(n, "axis", 1);
    return n->output(0);
  }
  // f2 padded by d cells of zeros; per displacement a Slice of it, the product with f1 and its
  // mean over channels; the means concatenated dy-major, as models/correlation.h orders them.
  std::string Correlation(const std::string& f1, const std::string& f2, int d, int stride, int64_t h, int64_t w,
                          int64_t) override {
    const std::string pads = Constant({0, 0, d, d, 0, 0, d, d});
    const std::string padded = Node("Pad", {f2, pads})->output(0);
    const std::string axes = Constant({2, 3});
    std::vector<std::string> maps;
    for (int dy = -d; dy <= d; dy += stride)
      for (int dx = -d; dx <= d; dx += stride) {
        const std::string starts = Constant({d + dy, d + dx}), ends = Constant({d + dy + h, d + dx + w});
        const std::string shifted = Node("Slice", {padded, starts, ends, axes})->output(0);
        onnx::NodeProto* mean = Node("ReduceMean", {Node("Mul", {f1, shifted})->output(0)});
        Ints(mean, "axes", {1});
        Int(mean, "keepdims", 1);
        maps.push_back(mean->output(0));
      }
    return Concat(maps);
  }
  // GraspNetImpl::CellsForward in 4-D nodes only (Slice, Mul, Add, Concat, Transpose, Flatten),
  // which OpenCV's DNN runs: per anchor a, channels a (D + 1) + j of the head's map are its
  // rectangle's value j (j = D: its score); the centres become offsets from the cells' middles.
  std::string Cells(const std::string& x, int64_t grid, int64_t anchors, int64_t dims) override {
    const int64_t G = grid;
    std::vector<float> mx(G * G), my(G * G);
    for (int64_t r = 0; r < G; ++r)
      for (int64_t c = 0; c < G; ++c) {
        mx[r * G + c] = static_cast<float>((c + 0.5) * (2.0 / G) - 1);
        my[r * G + c] = static_cast<float>((r + 0.5) * (2.0 / G) - 1);
      }
    const std::string middle_x = FloatConstant({1, 1, G, G}, mx), middle_y = FloatConstant({1, 1, G, G}, my);
    const std::string step = FloatConstant({1}, {static_cast<float>(2.0 / G)}), axis = Constant({1});
    auto channels = [&](int64_t from, int64_t to) {
      return Node("Slice", {x, Constant({from}), Constant({to}), axis})->output(0);
    };
    auto centre = [&](int64_t c, const std::string& middle) {
      return Node("Add", {Node("Mul", {channels(c, c + 1), step})->output(0), middle})->output(0);
    };
    std::vector<std::string> rects, scores;
    for (int64_t a = 0; a < anchors; ++a) {
      const int64_t c0 = a * (dims + 1);
      rects.push_back(centre(c0, middle_x));
      rects.push_back(centre(c0 + 1, middle_y));
      rects.push_back(channels(c0 + 2, c0 + dims));
      scores.push_back(channels(c0 + dims, c0 + dims + 1));
    }
    auto cells_last = [&](const std::vector<std::string>& parts) {  // [B, C, G, G] -> [B, G G C]
      onnx::NodeProto* t = Node("Transpose", {Concat(parts)});
      Ints(t, "perm", {0, 2, 3, 1});
      return Flatten(t->output(0));
    };
    return Concat({cells_last(rects), cells_last(scores)});
  }

 private:
  const torch::Tensor& Param(const std::string& name) {
    auto it = params_.find(name);
    if (it == params_.end()) throw Error("export: the model has no parameter " + name);
    if (!added_.count(name)) {
      added_[name] = true;
      const torch::Tensor t = it->second.to(torch::kFloat32).contiguous();
      onnx::TensorProto* p = g_->add_initializer();
      p->set_name(name);
      p->set_data_type(onnx::TensorProto::FLOAT);
      for (int64_t s : t.sizes()) p->add_dims(s);
      p->set_raw_data(std::string(static_cast<const char*>(t.data_ptr()), t.numel() * sizeof(float)));
    }
    return it->second;
  }
  std::string Constant(const std::vector<int64_t>& v) {
    const std::string name = "const_" + std::to_string(constants_++);
    onnx::TensorProto* p = g_->add_initializer();
    p->set_name(name);
    p->set_data_type(onnx::TensorProto::INT64);
    p->add_dims(static_cast<int64_t>(v.size()));
    for (int64_t x : v) p->add_int64_data(x);
    return name;
  }
  std::string FloatConstant(const std::vector<int64_t>& dims, const std::vector<float>& v) {
    const std::string name = "const_" + std::to_string(constants_++);
    onnx::TensorProto* p = g_->add_initializer();
    p->set_name(name);
    p->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) p->add_dims(d);
    for (float x : v) p->add_float_data(x);
    return name;
  }
  onnx::NodeProto* Node(const std::string& op, const std::vector<std::string>& inputs) {
    onnx::NodeProto* n = g_->add_node();
    n->set_op_type(op);
    n->set_name(op + "_" + std::to_string(nodes_));
    for (const auto& i : inputs) {
      if (params_.count(i)) Param(i);
      n->add_input(i);
    }
    n->add_output("t" + std::to_string(nodes_++));
    return n;
  }
  static void Ints(onnx::NodeProto* n, const std::string& name, const std::vector<int64_t>& v) {
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INTS);
    for (int64_t x : v) a->add_ints(x);
  }
  static void Int(onnx::NodeProto* n, const std::string& name, int64_t v) {
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INT);
    a->set_i(v);
  }
  static void Float(onnx::NodeProto* n, const std::string& name, float v) {
    onnx::AttributeProto* a = n->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::FLOAT);
    a->set_f(v);
  }

  onnx::GraphProto* g_;
  std::map<std::string, torch::Tensor> params_;
  std::map<std::string, bool> added_;
  int nodes_ = 0, constants_ = 0;
};

void TensorInfo(onnx::ValueInfoProto* v, const std::string& name, const std::vector<int64_t>& shape) {
  v->set_name(name);
  onnx::TypeProto_Tensor* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  for (size_t i = 0; i < shape.size(); ++i) {
    onnx::TensorShapeProto_Dimension* d = t->mutable_shape()->add_dim();
    if (i == 0) d->set_dim_param("batch");  // any batch size
    else d->set_dim_value(shape[i]);
  }
}

}  // namespace

void WriteOnnxFile(const ExportModel& m, const std::string& path) {
  onnx::ModelProto model;
  model.set_ir_version(6);  // opset 11's IR
  model.set_producer_name("graspvs");
  model.set_producer_version(GRASPVS_VERSION);
  model.set_doc_string("graspvs " + m.name + " (docs/export.md); metadata_props graspvs_meta holds its meta");
  onnx::OperatorSetIdProto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOpset);
  onnx::StringStringEntryProto* prop = model.add_metadata_props();
  prop->set_key("graspvs_meta");
  prop->set_value(m.meta.dump());

  onnx::GraphProto* g = model.mutable_graph();
  g->set_name(m.name);
  for (const auto& i : m.meta.at("inputs"))
    TensorInfo(g->add_input(), i.at("name").get<std::string>(), i.at("shape").get<std::vector<int64_t>>());
  OnnxWriter w(*m.module, g);
  const std::string out = WriteNet(m, m.InputNames(), w);
  // The last node's output takes the output's name.
  for (auto& n : *g->mutable_node())
    for (auto& o : *n.mutable_output())
      if (o == out) o = m.OutputName();
  TensorInfo(g->add_output(), m.OutputName(), {1, m.meta.at("output").at("dims").get<int64_t>()});
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw Error("export: the ONNX model of " + m.name + " does not pass onnx::checker: " + e.what());
  }
  std::ofstream f(path, std::ios::binary);
  if (!model.SerializeToOstream(&f)) throw Error(path + ": cannot write the ONNX model");
  f.close();
  if (!f) throw Error(path + ": cannot write");
}

}  // namespace graspvs
