#include <cstdio>
#include <iostream>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/config/config.h"
#include "graspvs/train/cv.h"
#include "graspvs/train/cv_compare.h"

namespace graspvs::app {

void RegisterCv(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "cv", "cross-validate the grasp recipe: K folds of objects (or images), every image scored once, whole");
  static std::string config, out, resume;
  static std::vector<std::string> rescore, compare;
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
  cmd->add_option("--compare", compare,
                  "two finished cv folders (--compare A --compare B): the images each got right, and the exact "
                  "McNemar p-value of their difference (nothing trains or scores)");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([cmd] {
    nlohmann::json r;
    // The fold options shape a new cv only; elsewhere the folder's own folds.json holds them.
    const bool fold_options =
        cmd->count("--folds") + cmd->count("--split") + cmd->count("--folds-file") > 0;
    if (fold_options && (!compare.empty() || !rescore.empty() || !resume.empty()))
      throw OptionError("--folds, --split and --folds-file shape a new cv: drop them with --compare, --rescore and "
                        "--resume (those use the cv folders' own folds)");
    if (!compare.empty()) {
      if (compare.size() != 2 || !config.empty() || !resume.empty() || !rescore.empty() || !sets.empty() || !out.empty())
        throw OptionError("--compare takes two cv folders, --compare A --compare B, and nothing else but --json");
      r = CompareCrossValidations(compare[0], compare[1]);
      if (json) return PrintJson(r);
      std::printf("A %s: %d / %d\nB %s: %d / %d\n", compare[0].c_str(), r["a"]["correct"].get<int>(),
                  r["images"].get<int>(), compare[1].c_str(), r["b"]["correct"].get<int>(), r["images"].get<int>());
      std::printf("both right %d, A only %d, B only %d, neither %d (%s)\n", r["both"].get<int>(), r["only_a"].get<int>(),
                  r["only_b"].get<int>(), r["neither"].get<int>(),
                  r["same_folds"].get<bool>() ? "the same folds" : "other folds: the training images differ too");
      std::printf("exact McNemar p = %.3g (two-sided, over the %d images they disagree on)\n",
                  r["p_exact"].get<double>(), r["only_a"].get<int>() + r["only_b"].get<int>());
      for (const auto& d : r["discordant"])
        std::printf("  image %d (%s): %s\n", d["id"].get<int>(), d["category"].get<std::string>().c_str(),
                    d["a"].get<bool>() ? "A right" : "B right");
      return;
    }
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
