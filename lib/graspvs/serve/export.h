// Trained models out of graspvs (`graspvs export`, docs/export.md), for both grasp networks and the four
// VS models, in three formats:
//   weights      a file Python's torch.load reads: {"format", "state_dict", "meta"}, the state
//                dict under the names python/graspvs/nets.py uses (LibTorch's own), no optimiser;
//   torchscript  a TorchScript module (torch.jit.load in Python, torch::jit::load in C++) whose
//                forward gives the network's output; built here from TorchScript source, so
//                exporting needs no Python;
//   onnx         an ONNX model (opset 11) that OpenCV's DNN module runs; Model 4's correlation
//                as Pad, Slice, Mul, ReduceMean and Concat.
// Every file carries `meta` (ExportMeta): the model, its inputs, their normalisation, the
// output's codec or units, the window rule and test-time views, the version and the config.
// Files are written atomically: a failed export leaves nothing. No LibTorch in this header.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace graspvs {

enum class ExportFormat { kWeights, kTorchScript, kOnnx };
// "weights" | "torchscript" | "onnx"; anything else is an OptionError listing them.
ExportFormat ParseExportFormat(const std::string& s);
std::string ExportFormatName(ExportFormat f);

struct ExportResult {
  std::string out;     // the file written
  std::string format;  // ExportFormatName
  std::string kind;    // "grasp" | "vs"
  std::string model;   // grasp_cnn, grasp_fcn, vs1..vs4
  int64_t bytes = 0;
  int64_t parameters = 0;  // trainable
  nlohmann::json meta;     // what the file carries
};

// Exports the model of a checkpoint (a .pt file or a run folder: its best.pt). Throws Error naming
// the checkpoint (missing, foreign, truncated, damaged) or the output (a folder, unwritable).
ExportResult ExportCheckpoint(const std::string& checkpoint_or_run, ExportFormat format, const std::string& out);

}  // namespace graspvs
