#include <cstdio>
#include <iostream>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/train/cv.h"

namespace graspvs::app {

void RegisterCv(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "cv", "cross-validate the grasp recipe: K folds of objects (or images), every image scored once, whole");
  static std::string config, out, resume;
  static std::vector<std::string> rescore;
  static std::vector<std::string> sets;
  static CvOptions options;
  static bool json = false;
  cmd->add_option("--config", config, "YAML grasp config (keys not given take the defaults)");
  cmd->add_option("--set", sets, "override a key: --set train.epochs=2 (repeatable)");
  cmd->add_option("--folds", options.folds, "number of folds K (default 5)");
  cmd->add_option("--split", options.split, "ow: folds of objects (z.txt; default) | iw: folds of images");
  cmd->add_option("--folds-file", options.folds_file, "reuse a folds.json from another cv folder");
  cmd->add_option("--out", out, "a new cv folder");
  cmd->add_option("--resume", resume, "continue the cv in this folder (scored folds are kept)");
  cmd->add_option("--rescore", rescore,
                  "score a finished cv's fold models again into --out, under --set predict.* (nothing trains; "
                  "--set train.select=last: each fold's last epoch instead of its best.pt); "
                  "several cv folders on the same folds (--rescore A --rescore B): each fold's models as an ensemble");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    nlohmann::json r;
    if (!rescore.empty()) {
      if (!config.empty() || !resume.empty() || out.empty())
        throw OptionError("--rescore FROM takes --out NEW and --set predict.*=...: drop --config and --resume");
      r = RescoreCrossValidation(rescore, sets, out);
    } else if (!resume.empty()) {
      if (!config.empty() || !sets.empty() || !out.empty())
        throw OptionError("--resume uses the cv folder's own config.yaml and folds.json: drop --config, --set, --out");
      r = ResumeCrossValidation(resume);
    } else {
      if (out.empty()) throw OptionError("give --out DIR (a new cv folder) or --resume DIR");
      r = CrossValidate(Config::Load(config, sets), options, out);
    }
    if (json) return PrintJson(r);
    std::printf("%s cross-validation, %d folds: %d of %d whole images correct: %.1f %% (95 %% CI %.1f-%.1f %%)\n",
                r["split"].get<std::string>().c_str(), r["folds"].get<int>(), r["correct"].get<int>(),
                r["images"].get<int>(), 100 * r["accuracy"].get<double>(), 100 * r["ci95"][0].get<double>(),
                100 * r["ci95"][1].get<double>());
    std::printf("  %-6s %-20s %7s %8s\n", "object", "category", "images", "correct");
    for (const auto& o : r["per_object"])
      std::printf("  %-6d %-20s %7d %8d\n", o["object"].get<int>(), o["category"].get<std::string>().c_str(),
                  o["images"].get<int>(), o["correct"].get<int>());
    for (const auto& f : r["per_fold"])
      std::printf("  fold %d: %d/%d, %.1f min of training\n", f["fold"].get<int>(), f["correct"].get<int>(),
                  f["images"].get<int>(), f["train_seconds"].get<double>() / 60);
    std::printf("  %s: cv.json, per_object.csv, montage.png (labels blue, prediction red)\n",
                r["out"].get<std::string>().c_str());
  });
}

}  // namespace graspvs::app
