#include <cstdio>

#include "commands.h"
#include "graspvs/serve/export.h"

namespace graspvs::app {

void RegisterExport(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "export", "write a trained model for Python (weights), TorchScript or ONNX users (docs/export.md)");
  static std::string checkpoint, format, out;
  static bool json = false;
  cmd->add_option("--checkpoint", checkpoint, "checkpoint file or run folder (grasp CNN or VS model)")->required();
  cmd->add_option("--format", format, "weights (torch.load), torchscript (torch.jit.load) or onnx (OpenCV DNN)")
      ->required();
  cmd->add_option("--out", out, "the file to write (written whole or not at all)")->required();
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    const ExportFormat f = ParseExportFormat(format);  // before the checkpoint loads
    const ExportResult r = ExportCheckpoint(checkpoint, f, out);
    if (json)
      return PrintJson({{"out", r.out}, {"format", r.format}, {"kind", r.kind}, {"model", r.model}, {"bytes", r.bytes},
                        {"parameters", r.parameters}, {"inputs", r.meta.at("inputs")}, {"output", r.meta.at("output")}});
    std::printf("%s: %s (%s, %lld trainable parameters) as %s, %.2f MB\n", r.out.c_str(), r.model.c_str(),
                r.kind.c_str(), static_cast<long long>(r.parameters), r.format.c_str(), r.bytes / 1e6);
  });
}

}  // namespace graspvs::app
