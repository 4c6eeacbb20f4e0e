#include <cstdio>
#include <filesystem>
#include <fstream>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/data/cornell.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/splits.h"
#include "graspvs/eval/grasp_eval.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/eval/vs_eval.h"
#include "graspvs/config/vs_config.h"

namespace graspvs::app {

namespace {

std::string run, config, checkpoint, out;
bool json = false;

// A VS run: MSE on its test pairs and batch-1 speed, one row of the paper's Table 6.
void EvalVs(const Config& cfg) {
  const std::string dir = !out.empty() ? out : !run.empty() ? run + "/eval" : "runs/eval";
  const nlohmann::json r =
      EvaluateVs(cfg, checkpoint.empty() ? run : checkpoint, dir, run.empty() ? "" : run + "/splits.json");
  if (json) return PrintJson(r);
  std::printf("%s (%s, %s split), %lld test pairs\n", r["model"].get<std::string>().c_str(),
              r["input"].get<std::string>().c_str(), r["split"].get<std::string>().c_str(),
              static_cast<long long>(r["pairs"].get<int64_t>()));
  std::printf("  %-6s %10s %12s %12s\n", "", "MSE", "RMSE (SI)", "zero-v MSE");
  for (const auto& [name, c] : r["per_component"].items())
    std::printf("  %-6s %10.4f %12.5f %12.4f\n", name.c_str(), c["mse"].get<double>(), c["rmse_si"].get<double>(),
                c["zero_velocity_mse"].get<double>());
  std::printf("  MSE %.4f (mean of 6; sum %.4f; zero velocity %.4f), in cm/s and deg/s\n", r["mse"].get<double>(),
              r["mse_sum"].get<double>(), r["zero_velocity_mse"].get<double>());
  std::printf("  by |label| (cm/s, deg/s)  pairs      MSE  zero-v MSE  mean cos  right way\n");
  for (const auto& b : r["by_label_norm"])
    std::printf("  %-22s %7lld %8.4f %11.4f %9.3f %9.1f%%\n", b["label_norm"].get<std::string>().c_str(),
                static_cast<long long>(b["pairs"].get<int64_t>()), b["mse"].get<double>(),
                b["zero_velocity_mse"].get<double>(), b["mean_cosine"].get<double>(),
                100 * b["right_way"].get<double>());
  std::printf("  batch-1 %.2f ms (%.1f fps); %lld parameters at this input size (paper %lld at 640x360)\n", r["batch1_ms"].get<double>(),
              r["fps"].get<double>(), static_cast<long long>(r["parameters"].get<int64_t>()),
              static_cast<long long>(r["paper_parameters"].get<int64_t>()));
  std::printf("  %s/vs_scatter.png: predicted vs true per component\n", dir.c_str());
}

}  // namespace

void RegisterEval(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "eval", "a run on its test split: grasp accuracy (Cornell rule), or VS velocity MSE and speed");
  static std::vector<std::string> sets;
  cmd->add_option("--run", run, "a run folder: its config, split and best checkpoint");
  cmd->add_option("--config", config, "a config (with --checkpoint), instead of --run");
  cmd->add_option("--checkpoint", checkpoint, "a checkpoint file or run folder (default: the run's best)");
  cmd->add_option("--set", sets, "override a key, e.g. --set eval.overlays=16");
  cmd->add_option("--out", out, "where eval.json and overlays go (default: RUN/eval)");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    if (run.empty() && (config.empty() || checkpoint.empty()))
      throw OptionError("give --run RUN_DIR, or --config FILE --checkpoint CKPT");
    const Config cfg = Config::Load(run.empty() ? config : run + "/config.yaml", sets);
    if (IsVsConfig(cfg)) return EvalVs(cfg);
    const GraspTrainConfig g = ReadGraspConfig(cfg);
    const CornellDataset ds = LoadCornell(g.data_root);
    // The run's own split file, so that the test images are the ones it never trained on.
    Splits splits;
    if (!run.empty())
      splits = ReadSplits(run + "/splits.json", ds);
    else if (!g.split_file.empty())
      splits = ReadSplits(g.split_file, ds);
    else
      splits = MakeSplits(ds, g.split);
    if (splits.test.empty())
      throw OptionError((run.empty() ? config : run) +
                        ": the split has no test images (data.test_fraction 0, as configs/grasp_sample.yaml "
                        "trains on everything): measure the recipe with graspvs cv");
    GraspPredictor predictor = GraspPredictor::FromCheckpoint(checkpoint.empty() ? run : checkpoint);
    const std::string dir = !out.empty() ? out : !run.empty() ? run + "/eval" : "runs/eval";
    const ImageCache cache(ds);
    nlohmann::json report = EvaluateGrasp(predictor, g, ds, cache, splits, dir);
    {
      std::ofstream f(dir + "/eval.json");
      f << report.dump(1) << "\n";
    }
    if (json) {
      PrintJson(report);
      return;
    }
    std::printf("%s split, %s\n", report["split"].get<std::string>().c_str(),
                report["checkpoint"].get<std::string>().c_str());
    std::printf("  augmented test instances: %6.2f %% of %ld (paper's protocol)\n",
                100 * report["instances"]["accuracy"].get<double>(), report["instances"]["count"].get<long>());
    std::printf("  whole test images:        %6.2f %% of %ld (predict's centred window)\n",
                100 * report["images"]["accuracy"].get<double>(), report["images"]["count"].get<long>());
    std::printf("  batch-1 latency:          %6.2f ms (%.0f fps)\n", report["latency_ms"].get<double>(),
                report["fps"].get<double>());
    std::printf("  overlays:                 %s\n", dir.c_str());
  });
}

}  // namespace graspvs::app
