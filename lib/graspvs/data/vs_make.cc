#include "graspvs/data/vs_make.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/partial_folder.h"
#include "graspvs/common/rng.h"
#include "graspvs/data/procedural.h"
#include "graspvs/data/vs_dataset.h"

namespace fs = std::filesystem;

namespace graspvs {

std::array<int, 3> VsMakeOptions::SceneCounts(int s) const {
  const int n = NumScenes();
  std::array<int, 3> out{};
  for (int k = 0; k < 3; ++k) out[k] = poses.count[k] / n + (s < poses.count[k] % n ? 1 : 0);
  return out;
}

int64_t VsMakeOptions::PlannedPairs() const {
  int64_t total = 0;
  for (int s = 0; s < NumScenes(); ++s) {
    const auto c = SceneCounts(s);
    total += PairCount(c[0], c[1], c[2]);
  }
  return total;
}

VsSceneSpec ParseSceneSpec(const std::string& item) {
  const size_t colon = item.find(':');
  const std::string kinds = std::string("kind:path with kind ") + kSceneKinds + " (leaves:<seed>)";
  if (colon == std::string::npos) throw OptionError("expected " + kinds + ", got '" + item + "'");
  VsSceneSpec spec;
  try {
    spec.kind = SceneKindFromString(item.substr(0, colon));
  } catch (const OptionError&) {
    throw OptionError("expected " + kinds + ", got '" + item + "'");
  }
  spec.path = item.substr(colon + 1);
  if (spec.path.empty()) throw OptionError("'" + item + "' has no path");
  if (spec.kind == SceneKind::kLeaves) LeavesSeed(spec.path);  // a whole number, checked before any work
  return spec;
}

namespace {

// "07_single_pcd0153r"; with copies, "007_single_pcd0153r_c1" (wide enough to sort by number).
std::string SceneName(int s, int scenes, int copies, const VsSceneSpec& spec) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%0*d_", scenes > 100 ? 3 : 2, s);
  std::string name = buf + ToString(spec.kind) + "_" + fs::path(spec.path).stem().string();
  if (copies > 1) name += "_c" + std::to_string(s % copies);
  return name;
}

// A contact sheet: each scene's first Low view (the nearest to the reference), 4 per row.
void WritePreview(const std::vector<cv::Mat>& views, const std::string& path) {
  if (views.empty()) return;
  const int cols = std::min<int>(4, views.size()), rows = (views.size() + cols - 1) / cols;
  const int w = 240, h = std::max(1, views[0].rows * w / views[0].cols);
  cv::Mat sheet(rows * h, cols * w, CV_8UC3, cv::Scalar::all(255));
  for (size_t i = 0; i < views.size(); ++i) {
    cv::Mat small;
    cv::resize(views[i], small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    small.copyTo(sheet(cv::Rect((i % cols) * w, (i / cols) * h, w, h)));
    cv::putText(sheet, std::to_string(i), cv::Point((i % cols) * w + 4, (i / cols) * h + 16),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  cv::imwrite(path, sheet);
}

}  // namespace

std::string VsMakeOptions::Validate() const {
  if (scenes.empty()) return "scenes.textures must list at least one photo";
  if (const std::string why = table.Validate(); !why.empty()) return why;
  if (!(min_visible >= 0 && min_visible <= 1)) return "scenes.min_visible must be in [0, 1]";
  if (const std::string why = camera.Validate(); !why.empty()) return why;
  const char* names[3] = {"high", "mid", "low"};
  for (int k = 0; k < 3; ++k) {
    if (poses.count[k] < 0) return std::string("poses.") + names[k] + " must be >= 0";
    for (double v : poses.sd[k])
      if (!(v >= 0)) return std::string("poses.") + names[k] + "_sd standard deviations must be >= 0";
    if (!(poses.orbit_deg[k] >= 0 && poses.orbit_deg[k] <= 30))
      return std::string("poses.") + names[k] + "_orbit_deg must be in [0, 30]";
  }
  if (const std::string why = vary.Validate(); !why.empty()) return why;
  const double lowest = vary.height_max > 0 ? vary.height_min : poses.reference[2];
  if (const double top = std::max(table.relief_m, vary.relief_max); top > 0 && !(lowest > top + 0.1))
    return std::string(vary.relief_max > 0 ? "scenes.vary_relief_max" : "scenes.relief_m") +
           ": the object's top must stay 10 cm below the lowest reference camera (poses.reference or "
           "scenes.vary_height_min)";
  if (poses.count[0] + poses.count[1] + poses.count[2] < 2 * static_cast<int64_t>(NumScenes()))
    return "poses.low: poses.high + poses.mid + poses.low must give each scene (scenes.copies per photo) at least 2 views";
  return photo.Validate();
}

namespace {

// Every photo as a scene on the table; a bad path fails here, before anything is written.
std::vector<PlanarScene> LoadPhotos(const VsMakeOptions& o) {
  std::vector<PlanarScene> photos;
  for (const VsSceneSpec& spec : o.scenes) {
    PlanarScene s = MakePlanarScene(spec.path, spec.kind, o.table.width_m, o.poses.reference, o.table.background);
    s.relief_m = o.table.relief_m;
    if (!o.vary.Varies() && VisibleObjectFraction(s, o.camera, o.poses.reference) < o.min_visible)
      throw OptionError(spec.path + ": the reference pose does not show the object (scenes.min_visible " +
                        std::to_string(o.min_visible) + "); check poses.reference, camera.* and scenes.width_m");
    photos.push_back(std::move(s));
  }
  return photos;
}

// Scene s: its photo's copy, varied from seeds of s alone; a variation whose reference view
// misses the object is redrawn.
VariedScene SceneOf(const VsMakeOptions& o, const std::vector<PlanarScene>& photos, int s) {
  const int photo = s / o.vary.copies;
  if (!o.vary.Varies()) return {photos[photo], o.poses.reference, 0};
  std::vector<const PlanarScene*> others;  // what scenes.vary_extra_object pastes
  for (const PlanarScene& p : photos)
    if (p.kind == SceneKind::kSingle && &p != &photos[photo]) others.push_back(&p);
  Rng rng(Rng::Derive(o.seed ^ 0x5CE7E5, s));
  for (int tries = 0; tries < 100; ++tries) {
    VariedScene v = VaryScene(photos[photo], o.poses.reference, o.table.width_m, o.vary, others, rng);
    if (VisibleObjectFraction(v.scene, o.camera, v.reference) >= std::min(o.vary.reference_visible, 0.999)) return v;
  }
  throw OptionError(o.scenes[photo].path + ": 100 varied scenes in a row do not show the object from their "
                    "reference pose; narrow scenes.vary_height, vary_width, vary_tilt_deg or vary_shift");
}

// Renders scene s into `tmp`/<name>; returns its summary entry, and in "preview" the file of its
// first Low view (the nearest to the reference), for the contact sheet.
nlohmann::json RenderScene(const VsMakeOptions& o, const VariedScene& varied, int s, const fs::path& tmp) {
  const PlanarScene& scene = varied.scene;
  const Pose6& reference = varied.reference;
  const VsSceneSpec& spec = o.scenes[s / o.vary.copies];
  const std::string name = SceneName(s, o.NumScenes(), o.vary.copies, spec);
  const fs::path dir = tmp / name;
  fs::create_directories(dir);
  cv::imwrite((dir / "texture.png").string(), scene.texture);
  const auto counts = o.SceneCounts(s);
  Rng rng(Rng::Derive(o.seed, s));
  std::vector<VsView> views;
  VsSceneManifest m;
  m.texture = "texture.png";
  m.kind = scene.kind;
  m.width_m = scene.width_m;
  m.background = scene.background;
  m.object_box = scene.object_box;
  m.camera = o.camera;
  m.reference = reference;
  m.turn_deg = varied.turn_deg;
  m.relief_m = scene.relief_m;
  m.seed = o.seed;
  ViewRange* ranges[3] = {&m.high, &m.mid, &m.low};
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  // what the reference camera looks at
  if (!ViewedTablePoint(reference, &pivot) && o.poses.orbit_deg != std::array<double, 3>{0, 0, 0})
    throw OptionError(spec.path + ": poses.*_orbit_deg: the reference camera does not look at the table");
  int dropped = 0;
  std::string preview;
  for (int k = 0; k < 3; ++k) {
    ranges[k]->first = static_cast<int>(views.size());
    for (int i = 0; i < counts[k]; ++i) {
      VsView v;
      v.n = static_cast<int>(views.size());
      v.set = static_cast<PoseSet>(k);
      for (int tries = 0;; ++tries) {
        if (tries == 1000)
          throw OptionError(spec.path + ": 1000 poses in a row miss the object; lower poses." + ToString(v.set) +
                            "_sd or scenes.min_visible");
        for (int a = 0; a < 6; ++a) v.pose[a] = reference[a] + o.poses.sd[k][a] * rng.Normal();
        if (o.poses.orbit_deg[k] > 0) {  // (no draw at 0: the paper's sets stay as they were)
          const double ax = o.poses.orbit_deg[k] * rng.Normal(), ay = o.poses.orbit_deg[k] * rng.Normal();
          v.pose = OrbitAbout(v.pose, pivot, ax, ay);
        }
        if (VisibleObjectFraction(scene, o.camera, v.pose) >= o.min_visible) break;
        ++dropped;  // the authors too kept only the views that show the object
      }
      const cv::Mat img = RenderView(scene, o.camera, v.pose, o.photo, Rng::Derive(rng.Next(), v.n));
      const std::string file = name + "/" + std::to_string(v.n) + ".png";
      if (!cv::imwrite((tmp / file).string(), img, {cv::IMWRITE_PNG_COMPRESSION, 1}))
        throw Error((tmp / file).string() + ": cannot write");
      if (k == 2 && i == 0) preview = file;
      views.push_back(v);
    }
    ranges[k]->last = static_cast<int>(views.size()) - 1;
  }
  WriteVsLabels((dir / "Labels.txt").string(), views);
  WriteSceneManifest((dir / "scene.yaml").string(), m);
  const int64_t pairs = PairCount(counts[0], counts[1], counts[2]);
  spdlog::info("scene {}/{} {}: {} views ({} poses dropped), {} pairs", s + 1, o.NumScenes(), name, views.size(),
               dropped, pairs);
  return {{"name", name}, {"texture", spec.path}, {"kind", ToString(scene.kind)}, {"width_m", scene.width_m},
          {"relief_m", scene.relief_m}, {"reference", reference}, {"high", counts[0]}, {"mid", counts[1]},
          {"low", counts[2]}, {"dropped", dropped}, {"pairs", pairs}, {"preview", preview}};
}

}  // namespace

void BeginVsDataset(const VsMakeOptions& o, const std::string& out_dir) {
  if (const std::string why = o.Validate(); !why.empty()) throw OptionError(why);
  const PartialFolder folder(out_dir);
  folder.RefuseNonEmptyOut();  // before reading every photo
  LoadPhotos(o);
  folder.Begin();
}

void RenderVsDatasetPart(const VsMakeOptions& o, const std::string& out_dir, int part, int parts,
                         const std::function<void(int, int)>& progress) {
  if (parts < 1 || part < 0 || part >= parts)
    throw OptionError("part " + std::to_string(part) + " of " + std::to_string(parts) + " does not exist");
  const PartialFolder folder(out_dir);
  folder.RequireBegun();
  const std::vector<PlanarScene> photos = LoadPhotos(o);
  for (int s = part; s < o.NumScenes(); s += parts) {
    folder.MarkDone(s, RenderScene(o, SceneOf(o, photos, s), s, folder.tmp()));
    if (progress) progress(folder.CountDone(), o.NumScenes());
  }
}

nlohmann::json FinishVsDataset(const VsMakeOptions& o, const std::string& out_dir, double seconds) {
  const PartialFolder folder(out_dir);
  nlohmann::json summary = {{"root", folder.out()}, {"scenes", nlohmann::json::array()}};
  std::vector<cv::Mat> previews;
  int64_t views_total = 0, dropped_total = 0, pairs_total = 0;
  for (nlohmann::json& entry : folder.Collect(o.NumScenes(), "scene")) {
    if (const std::string p = entry["preview"]; !p.empty())
      previews.push_back(cv::imread((fs::path(folder.tmp()) / p).string()));
    entry.erase("preview");
    views_total += entry["high"].get<int64_t>() + entry["mid"].get<int64_t>() + entry["low"].get<int64_t>();
    dropped_total += entry["dropped"].get<int64_t>();
    pairs_total += entry["pairs"].get<int64_t>();
    summary["scenes"].push_back(std::move(entry));
  }
  summary["views"] = views_total;
  summary["dropped"] = dropped_total;
  summary["pairs"] = pairs_total;
  summary["seconds"] = seconds;
  WritePreview(previews, (fs::path(folder.tmp()) / "preview.png").string());
  std::ofstream((fs::path(folder.tmp()) / "summary.json").string()) << summary.dump(2) << "\n";
  folder.Commit();
  return summary;
}

void AbandonVsDataset(const std::string& out_dir) { PartialFolder(out_dir).Abandon(); }

nlohmann::json MakeVsDataset(const VsMakeOptions& o, const std::string& out_dir,
                             const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  BeginVsDataset(o, out_dir);
  try {
    RenderVsDatasetPart(o, out_dir, 0, 1, progress);
    return FinishVsDataset(o, out_dir, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (...) {
    AbandonVsDataset(out_dir);
    throw;
  }
}

}  // namespace graspvs
