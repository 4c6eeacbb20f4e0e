// The visual-servoing dataset on disk, its reader, the pair builder and the splits. No LibTorch.
//
// A dataset is a folder of scene folders. A scene folder holds `<n>.png` (the views), Labels.txt
// (one line per view: `n x y z alpha beta gamma`, the camera pose of DESIGN.md; the authors'
// `(n, [x, y, z, alpha, beta, gamma])` lines are read too) and, optionally, scene.yaml: the
// manifest that `graspvs vs-dataset make` writes (texture, table placement, intrinsics, which
// views belong to the High / Mid / Low pose sets). A folder from a real robot needs only the
// PNGs and Labels.txt; without sets, every pair of its views is used.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspvs/data/vs_scene.h"
#include "graspvs/geometry/pose.h"

namespace graspvs {

enum class PoseSet : int8_t { kHigh, kMid, kLow, kAll };
std::string ToString(PoseSet s);

struct VsView {
  int n = 0;               // the file <n>.png
  Pose6 pose{};            // 0Hc of the capture
  PoseSet set = PoseSet::kAll;
};

// Inclusive range of view numbers that form a pose set.
struct ViewRange {
  int first = 0, last = -1;
  bool Contains(int n) const { return n >= first && n <= last; }
  int size() const { return last - first + 1; }
};

struct VsSceneManifest {
  std::string texture;
  SceneKind kind = SceneKind::kSingle;
  double width_m = 1.0;
  int background = 96;
  cv::Rect2d object_box;       // texture pixels
  CameraIntrinsics camera;
  Pose6 reference{};
  double turn_deg = 0;         // the photo turned on the table (PlaceTexture); optional, 0
  double relief_m = 0;         // the object box's height as a box (PlanarScene); optional, 0
  ViewRange high, mid, low;    // empty ranges when absent
  uint64_t seed = 0;
};

struct VsScene {
  std::string dir, name;       // name: the folder's name
  std::vector<VsView> views;   // sorted by n
  bool has_manifest = false;
  VsSceneManifest manifest;

  std::string ImagePath(int view) const;  // of views[view]
  int Count(PoseSet s) const;
};

// The scene a manifest describes: its texture (read from the scene folder) laid as it was
// rendered. DataError when the scene has no manifest.
PlanarScene ManifestScene(const VsScene& scene);

struct VsDataset {
  std::string root;
  std::vector<VsScene> scenes;  // sorted by name
  int64_t NumViews() const;
};

// Labels.txt: `n x y z a b g` or `(n, [x, y, z, a, b, g])`; '#' starts a comment; blank lines
// are skipped. A malformed line, a non-finite value or a repeated n is a ParseError (file, line).
std::vector<VsView> ReadVsLabels(const std::string& path);
void WriteVsLabels(const std::string& path, const std::vector<VsView>& views);

void WriteSceneManifest(const std::string& path, const VsSceneManifest& m);
VsSceneManifest ReadSceneManifest(const std::string& path);  // ParseError naming the key

// Every subfolder holding a Labels.txt is a scene; each view's PNG must exist. DataError when
// the folder has no scene, ParseError for a bad file.
VsDataset LoadVsDataset(const std::string& root);

// A pair: indices into one scene's views. An index, never a copy of the images.
struct VsPair {
  int32_t scene = 0, desired = 0, current = 0;
};

// The paper's pairing inside one scene with h / m / l views in the High / Mid / Low sets (and a
// views with no set): h*l + m*l + C(l,2) + C(m,2) + C(a,2).
int64_t PairCount(int64_t high, int64_t mid, int64_t low, int64_t all = 0);

// The pairs of every scene. Desired-image rule: in High x Low and Mid x Low the Low view (the one
// nearer the reference pose) is the desired image and the other the current one; within a set,
// a coin seeded by (seed, scene, i, j) picks which of the two is desired, so both directions of
// motion appear.
std::vector<VsPair> BuildPairs(const VsDataset& ds, uint64_t seed);

enum class VsSplitMode { kPairs, kScenes };
VsSplitMode VsSplitModeFromString(const std::string& s);  // throws OptionError
std::string ToString(VsSplitMode m);

struct VsSplitOptions {
  VsSplitMode mode = VsSplitMode::kPairs;
  double train = 0.80, val = 0.15, test = 0.05;
  uint64_t seed = 0;
  std::string Validate() const;  // "" or "data.<key> ..."
};

struct VsSplits {
  VsSplitMode mode = VsSplitMode::kPairs;
  std::vector<VsPair> train, val, test;
  std::vector<std::string> val_scenes, test_scenes;  // scenes mode: the held-out scenes
};

// kPairs: the paper's random split of all pairs (80 / 15 / 5 by default). kScenes: whole scenes
// held out for test and validation (at least one each when its fraction is > 0): the honest
// number for unseen scenes. Deterministic in (pairs, seed).
VsSplits SplitVsPairs(const VsDataset& ds, const std::vector<VsPair>& pairs, const VsSplitOptions& o);

}  // namespace graspvs
