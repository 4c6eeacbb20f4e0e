// The VS dataset generator: per scene, camera poses drawn from the paper's three Gaussians
// (High / Mid / Low around one reference pose), each view rendered from a real photo on the
// table (data/vs_scene.h) and written in the on-disk form data/vs_dataset.h reads. No LibTorch.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graspvs/data/vs_scene.h"
#include "graspvs/geometry/pose.h"

namespace graspvs {

struct VsSceneSpec {
  SceneKind kind = SceneKind::kSingle;
  std::string path;
};
// "kind:path" (kind single | multiple | book | glossy | leaves, whose path is a seed: leaves:7); throws OptionError.
VsSceneSpec ParseSceneSpec(const std::string& item);

// The paper's pose sets: High, Mid, Low (index 0, 1, 2).
struct PoseSets {
  Pose6 reference{0.288, 0.344, 0.532, 175.8, -5.5, 90.0};
  std::array<Pose6, 3> sd{{{0.080, 0.080, 0.080, 5, 5, 5}, {0.030, 0.030, 0.030, 2, 2, 2}, {0.010, 0.010, 0.005, 1, 1, 1}}};
  std::array<int, 3> count{1992, 1890, 1680};  // views per set over all scenes
  // Per set, the sd (deg) of a turn about the point the reference camera looks at, after the
  // per-axis draw: the sideways move and the turn that shift the image alike, paired as an
  // orbit, so that the pairs teach what else tells them apart (perspective). 0: the paper's.
  std::array<double, 3> orbit_deg{0, 0, 0};
};

struct VsMakeOptions {
  uint64_t seed = 0;
  std::vector<VsSceneSpec> scenes;  // no default here: the photos are the config's (defaults.cc)
  TableOptions table;
  double min_visible = 0.6;
  CameraIntrinsics camera;
  PoseSets poses;
  PhotometricOptions photo;
  SceneVariation vary;  // scenes.copies and scenes.vary_*: each photo gives vary.copies scenes

  // Scenes the dataset will hold: every photo's copies (scene s is photo s / copies).
  int NumScenes() const { return static_cast<int>(scenes.size()) * vary.copies; }
  // Views of each set in scene `s`: the totals spread evenly, the remainder to the first scenes.
  std::array<int, 3> SceneCounts(int s) const;
  // Pairs the configuration gives, from the counts alone (nothing rendered).
  int64_t PlannedPairs() const;
  std::string Validate() const;  // "" or "<config key> ..." (scenes.*, camera.*, poses.*, photometric.*)
};
// Writes one folder per scene into `out_dir` (created; an existing non-empty folder is refused),
// through a temporary sibling folder renamed at the end: an interrupted run leaves nothing.
// Views that show less than min_visible of the object are redrawn (and counted as dropped); so
// is a scene variation whose reference view does not show it.
// `progress(scene, scenes)` is called after each scene. Returns a summary (also summary.json).
nlohmann::json MakeVsDataset(const VsMakeOptions& o, const std::string& out_dir,
                             const std::function<void(int, int)>& progress = {});

// The same dataset made in parts, by several processes (`vs-dataset make --nproc N`): scenes are
// independent (each draws from seeds of its own index), so part p of n renders the scenes
// s = p, p + n, ... and the assembled folder holds the same files as MakeVsDataset's.
//   BeginVsDataset     validates, reads every photo, refuses a non-empty out_dir, and makes a
//                      fresh <out_dir>.partial (before any part starts)
//   RenderVsDatasetPart  renders its scenes into <out_dir>.partial; `progress(done, scenes)`
//                      counts every part's finished scenes
//   FinishVsDataset    after every part: the summary (also summary.json), preview.png, and the
//                      rename to out_dir; a scene no part finished is an Error
//   AbandonVsDataset   removes <out_dir>.partial (what a failed part leaves)
void BeginVsDataset(const VsMakeOptions& o, const std::string& out_dir);
void RenderVsDatasetPart(const VsMakeOptions& o, const std::string& out_dir, int part, int parts,
                         const std::function<void(int, int)>& progress = {});
nlohmann::json FinishVsDataset(const VsMakeOptions& o, const std::string& out_dir, double seconds);
void AbandonVsDataset(const std::string& out_dir);

}  // namespace graspvs
