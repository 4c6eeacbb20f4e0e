#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/data/cornell.h"
#include "graspvs/data/crops.h"
#include "graspvs/data/splits.h"
#include "graspvs/data/summary.h"
#include "graspvs/viz/overlay.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"

namespace graspvs::app {

namespace {

struct DatasetArgs {
  std::string root = "datasets/cornell-sample";
  std::string out;
  std::string splits_file;
  CropOptions crops;
  uint64_t seed = 0;
  int preview = 16;
  std::string augment_config;
  bool json = false;
};

void PrintText(const nlohmann::json& s) {
  const auto& inst = s["instances"];
  const auto& per = inst["per_image"];
  std::printf("Cornell dataset at %s\n", s["root"].get<std::string>().c_str());
  std::printf("  images                 %d\n", s["images"].get<int>());
  std::printf("  rectangles             %d positive, %d negative\n",
              s["rectangles"]["positive"].get<int>(), s["rectangles"]["negative"].get<int>());
  std::printf("  NaN rectangles skipped %d\n", s["nan_rectangles_skipped"].get<int>());
  std::printf("  objects                %d%s\n", s["objects"].get<int>(),
              s["object_map"].get<std::string>().empty() ? " (no z.txt)" : "");
  std::printf("  crop                   %dx%d window -> %dx%d, stride %g px\n",
              s["crop"]["window"].get<int>(), s["crop"]["window"].get<int>(),
              s["crop"]["out_size"].get<int>(), s["crop"]["out_size"].get<int>(),
              s["crop"]["stride"].get<double>());
  std::printf("  instances              %ld (per image: min %d, median %.1f, mean %.1f, max %d;"
              " %d images with none)\n",
              inst["total"].get<long>(), per["min"].get<int>(), per["median"].get<double>(),
              per["mean"].get<double>(), per["max"].get<int>(), per["zero"].get<int>());
  std::printf("  full CGD estimate      %ld instances over %d images (paper: 297,338)\n",
              inst["full_cgd_estimate"].get<long>(), kFullCgdImages);
  for (const auto& [mode, m] : s["splits"].items()) {
    std::printf("  split %s (seed %lu)\n", mode.c_str(), m["seed"].get<unsigned long>());
    for (const std::string name : {"train", "val", "test"})
      std::printf("    %-5s %4d images %3d objects %7ld instances\n", name.c_str(),
                  m[name]["images"].get<int>(), m[name]["objects"].get<int>(),
                  m[name]["instances"].get<long>());
  }
  if (s.contains("files"))
    for (const auto& [k, v] : s["files"].items())
      std::printf("  wrote %-16s %s\n", k.c_str(), v.get<std::string>().c_str());
}

}  // namespace

void RegisterDataset(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "dataset", "summarise a Cornell-format dataset: images, rectangles, objects, splits, crops");
  static DatasetArgs a;
  cmd->add_option("--root", a.root, "dataset folder (flat, or 01..10 subfolders)")
      ->capture_default_str();
  cmd->add_option("--stride", a.crops.stride, "crop offset grid step, px")->capture_default_str();
  cmd->add_option("--window", a.crops.window, "crop window side, px")->capture_default_str();
  cmd->add_option("--seed", a.seed, "seed of the splits, target draws and preview")
      ->capture_default_str();
  cmd->add_option("--splits", a.splits_file, "reuse this split file instead of making IW and OW");
  cmd->add_option("--out", a.out, "write splits_iw.json, splits_ow.json and crops.png here");
  cmd->add_option("--preview", a.preview, "crops in the preview picture")->capture_default_str();
  cmd->add_option("--augment-config", a.augment_config,
                  "also write crops_augmented.png: the preview's crops under this config's augment.*");
  cmd->add_flag("--json", a.json, "print one JSON object");
  cmd->callback([] {
    a.crops.seed = a.seed;
    const CornellDataset ds = LoadCornell(a.root);
    std::vector<Splits> splits;
    if (!a.splits_file.empty()) {
      splits.push_back(ReadSplits(a.splits_file, ds));
    } else {
      SplitOptions o;
      o.seed = a.seed;
      splits.push_back(MakeSplits(ds, o));
      if (ds.HasObjects()) {
        o.mode = SplitMode::kObjectWise;
        splits.push_back(MakeSplits(ds, o));
      } else {
        spdlog::warn("{}: no z.txt, so no object-wise split", a.root);
      }
    }
    nlohmann::json summary = DatasetSummary(ds, a.crops, splits);

    if (!a.out.empty()) {
      std::filesystem::create_directories(a.out);
      nlohmann::json files = nlohmann::json::object();
      for (const Splits& s : splits) {
        const std::string path = a.out + "/splits_" + ToString(s.mode) + ".json";
        WriteSplits(s, path);
        files["splits_" + ToString(s.mode)] = path;
      }
      // The preview shows training crops of the first split: what the network will see.
      const auto index = BuildCropIndex(ds, ImageIndices(ds, splits[0].train), a.crops);
      if (a.preview > 0 && !index.empty()) {
        const std::string path = a.out + "/crops.png";
        WriteImage(path, CropPreview(ds, index, a.crops, a.preview, a.seed));
        files["preview"] = path;
        if (!a.augment_config.empty()) {
          const GraspTrainConfig g = ReadGraspConfig(Config::Load(a.augment_config));
          const std::string aug_path = a.out + "/crops_augmented.png";
          WriteImage(aug_path, CropPreview(ds, index, a.crops, a.preview, a.seed, g.augment));
          files["preview_augmented"] = aug_path;
        }
      }
      summary["files"] = files;
    }
    if (a.json)
      PrintJson(summary);
    else
      PrintText(summary);
  });
}

}  // namespace graspvs::app
