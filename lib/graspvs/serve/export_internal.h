// The pieces behind export.h, for serve/ and its tests: a model ready to export, the three
// writers, and the one walk over a network's layers that both the TorchScript and the ONNX
// writer follow (so the architecture is read from the module, once, not restated per format).
#pragma once

#include <torch/nn/module.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace graspvs {

struct ExportModel {
  std::string kind;  // "grasp" | "vs"
  std::string name;  // grasp_cnn, grasp_fcn, vs1..vs4
  std::shared_ptr<torch::nn::Module> module;  // eval mode, weights loaded
  nlohmann::json meta;  // "inputs": [{"name", "shape"}], "output": {"name", ...}, ...
  std::vector<std::string> InputNames() const;
  std::string OutputName() const;
};

// The checkpoint's model and its meta (kind, model, options, inputs, normalisation, output,
// window and views for the grasp CNN, version, config, checkpoint counters).
ExportModel LoadExportModel(const std::string& checkpoint_path);

void WriteWeightsFile(const ExportModel& m, const std::string& path);
void WriteTorchScriptFile(const ExportModel& m, const std::string& path);
void WriteOnnxFile(const ExportModel& m, const std::string& path);  // export_onnx.cc

// What a network is made of, as an exporter writes it: each call takes value names and returns
// the name of its result. Layer arguments are the module paths of their parameters ("trunk.conv1").
class NetWriter {
 public:
  virtual ~NetWriter() = default;
  virtual std::string Conv(const std::string& x, const std::string& layer, int stride, int padding) = 0;
  virtual std::string BatchNorm(const std::string& x, const std::string& layer, double eps) = 0;
  virtual std::string Relu(const std::string& x) = 0;
  virtual std::string MaxPool2(const std::string& x) = 0;  // 2x2, stride 2, floor
  virtual std::string Flatten(const std::string& x) = 0;   // [B, C, H, W] -> [B, C * H * W]
  virtual std::string Linear(const std::string& x, const std::string& layer) = 0;
  virtual std::string Concat(const std::vector<std::string>& xs) = 0;  // on channels (dim 1)
  // models/correlation.h on feature maps of h x w.
  virtual std::string Correlation(const std::string& f1, const std::string& f2, int max_displacement, int stride,
                                  int64_t h, int64_t w, int64_t channels) = 0;
  // grasp_fcn's cells (GraspNetImpl::CellsForward): x is the head's [B, A (D + 1), G, G] map;
  // returns [B, G G A D + G G A], the rectangles (centres offset from their cells' middles) and
  // then the scores, rectangle k = cell * A + anchor, cells row-major.
  virtual std::string Cells(const std::string& x, int64_t grid, int64_t anchors, int64_t dims) = 0;
};

// Writes m's network on `inputs` (InputNames() order) and returns the output's name. Throws Error
// for a module this walk does not know.
std::string WriteNet(const ExportModel& m, const std::vector<std::string>& inputs, NetWriter& w);

}  // namespace graspvs
