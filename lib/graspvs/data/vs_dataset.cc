#include "graspvs/data/vs_dataset.h"

#include "graspvs/data/image_io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <set>
#include <sstream>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "graspvs/common/yaml_keys.h"

namespace fs = std::filesystem;

namespace graspvs {

std::string ToString(PoseSet s) {
  switch (s) {
    case PoseSet::kHigh: return "high";
    case PoseSet::kMid: return "mid";
    case PoseSet::kLow: return "low";
    case PoseSet::kAll: return "all";
  }
  return "?";
}

std::string VsScene::ImagePath(int view) const {
  return dir + "/" + std::to_string(views.at(view).n) + ".png";
}

int VsScene::Count(PoseSet s) const {
  return static_cast<int>(std::count_if(views.begin(), views.end(), [s](const VsView& v) { return v.set == s; }));
}

int64_t VsDataset::NumViews() const {
  int64_t n = 0;
  for (const VsScene& s : scenes) n += static_cast<int64_t>(s.views.size());
  return n;
}

std::vector<VsView> ReadVsLabels(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open");
  std::vector<VsView> views;
  std::set<int> seen;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::string s = line;
    for (char& c : s)
      if (c == ',' || c == '[' || c == ']' || c == '(' || c == ')' || c == '\r' || c == '\t') c = ' ';
    std::istringstream words(s);
    std::string first;
    if (!(words >> first)) continue;  // blank
    VsView v;
    size_t used = 0;
    try {
      v.n = std::stoi(first, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != first.size() || v.n < 0)
      throw ParseError(path, line_no, "expected 'n x y z alpha beta gamma' with n a view number, got '" + line + "'");
    for (double& x : v.pose) {
      std::string w;
      if (!(words >> w)) throw ParseError(path, line_no, "expected 6 pose numbers after the view number");
      try {
        x = std::stod(w, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != w.size()) throw ParseError(path, line_no, "'" + w + "' is not a number");
      if (!std::isfinite(x)) throw ParseError(path, line_no, "pose value '" + w + "' is not finite");
    }
    std::string extra;
    if (words >> extra) throw ParseError(path, line_no, "unexpected '" + extra + "' after the 6 pose numbers");
    if (const std::string why = PoseRangeError(v.pose); !why.empty()) throw ParseError(path, line_no, why);
    if (!seen.insert(v.n).second) throw ParseError(path, line_no, "view " + first + " is listed twice");
    views.push_back(v);
  }
  std::sort(views.begin(), views.end(), [](const VsView& a, const VsView& b) { return a.n < b.n; });
  return views;
}

void WriteVsLabels(const std::string& path, const std::vector<VsView>& views) {
  std::ofstream out(path);
  out << "# n x y z (m) alpha beta gamma (deg): camera pose in the base frame, R = Rz*Ry*Rx\n";
  out << std::setprecision(9);
  for (const VsView& v : views) {
    out << v.n;
    for (double x : v.pose) out << ' ' << x;
    out << '\n';
  }
  if (!out) throw Error(path + ": cannot write");
}

namespace {

YAML::Node Range(const ViewRange& r) {
  YAML::Node n(YAML::NodeType::Sequence);
  n.push_back(r.first);
  n.push_back(r.last);
  return n;
}

template <typename T>
T Need(const YAML::Node& root, const std::string& path, const std::string& key) {
  // operator[] on a node that is not a map throws yaml-cpp's own error (found by fuzz_scene_yaml).
  if (!root.IsMap()) throw ParseError(path, root.Mark().line + 1, "expected a map of keys around '" + key + "'");
  const YAML::Node n = root[key];
  if (!n) throw ParseError(path, 0, "missing key '" + key + "'");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ParseError(path, n.Mark().line + 1, "bad value for '" + key + "'");
  }
}

}  // namespace

void WriteSceneManifest(const std::string& path, const VsSceneManifest& m) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Comment("graspvs VS scene: a photo on the table (z = 0), seen by a pinhole camera");
  out << YAML::Key << "texture" << YAML::Value << m.texture;
  out << YAML::Key << "kind" << YAML::Value << ToString(m.kind);
  out << YAML::Key << "width_m" << YAML::Value << m.width_m;
  out << YAML::Key << "background" << YAML::Value << m.background;
  out << YAML::Key << "object_box" << YAML::Value << YAML::Flow
      << std::vector<double>{m.object_box.x, m.object_box.y, m.object_box.width, m.object_box.height};
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << m.camera.width << YAML::Key << "height" << YAML::Value
      << m.camera.height << YAML::Key << "fx" << YAML::Value << m.camera.fx << YAML::Key << "fy"
      << YAML::Value << m.camera.fy << YAML::Key << "cx" << YAML::Value << m.camera.cx << YAML::Key
      << "cy" << YAML::Value << m.camera.cy << YAML::EndMap;
  out << YAML::Key << "reference" << YAML::Value << YAML::Flow
      << std::vector<double>(m.reference.begin(), m.reference.end());
  if (m.turn_deg != 0) out << YAML::Key << "turn_deg" << YAML::Value << m.turn_deg;
  if (m.relief_m != 0) out << YAML::Key << "relief_m" << YAML::Value << m.relief_m;
  out << YAML::Key << "sets" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "high" << YAML::Value << YAML::Flow << Range(m.high);
  out << YAML::Key << "mid" << YAML::Value << YAML::Flow << Range(m.mid);
  out << YAML::Key << "low" << YAML::Value << YAML::Flow << Range(m.low);
  out << YAML::EndMap;
  out << YAML::Key << "seed" << YAML::Value << m.seed;
  out << YAML::EndMap;
  std::ofstream f(path);
  f << out.c_str() << "\n";
  if (!f) throw Error(path + ": cannot write");
}

VsSceneManifest ReadSceneManifest(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ParseError(path, e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw ParseError(path, 0, "a scene manifest is a map of keys");
  for (const YAML::Node& map : {root, root["camera"], root["sets"]})
    if (DuplicateKey d; FindDuplicateKey(map, &d))
      throw ParseError(path, d.again.line + 1, "'" + d.key + "' is given twice (also on line " +
                                                  std::to_string(d.first.line + 1) + "): keep one");
  VsSceneManifest m;
  m.texture = Need<std::string>(root, path, "texture");
  try {
    m.kind = SceneKindFromString(Need<std::string>(root, path, "kind"));
  } catch (const OptionError& e) {
    throw ParseError(path, root["kind"].Mark().line + 1, e.what());
  }
  m.width_m = Need<double>(root, path, "width_m");
  m.background = Need<int>(root, path, "background");
  const auto box = Need<std::vector<double>>(root, path, "object_box");
  if (box.size() != 4) throw ParseError(path, root["object_box"].Mark().line + 1, "object_box is [x, y, w, h]");
  m.object_box = cv::Rect2d(box[0], box[1], box[2], box[3]);
  const YAML::Node cam = root["camera"];
  if (!cam || !cam.IsMap()) throw ParseError(path, 0, "missing map 'camera'");
  m.camera.width = Need<int>(cam, path, "width");
  m.camera.height = Need<int>(cam, path, "height");
  m.camera.fx = Need<double>(cam, path, "fx");
  m.camera.fy = Need<double>(cam, path, "fy");
  m.camera.cx = Need<double>(cam, path, "cx");
  m.camera.cy = Need<double>(cam, path, "cy");
  if (const std::string why = m.camera.Validate(); !why.empty())
    throw ParseError(path, cam.Mark().line + 1, why);
  const auto ref = Need<std::vector<double>>(root, path, "reference");
  if (ref.size() != 6) throw ParseError(path, root["reference"].Mark().line + 1, "reference is 6 numbers");
  std::copy(ref.begin(), ref.end(), m.reference.begin());
  if (const YAML::Node sets = root["sets"]) {
    if (!sets.IsMap()) throw ParseError(path, sets.Mark().line + 1, "sets is a map {high: [first, last], ...}");
    for (auto [key, range] : {std::pair{"high", &m.high}, {"mid", &m.mid}, {"low", &m.low}}) {
      const auto r = Need<std::vector<int>>(sets, path, key);
      if (r.size() != 2) throw ParseError(path, sets[key].Mark().line + 1, std::string(key) + " is [first, last]");
      *range = {r[0], r[1]};
    }
  }
  if (root["seed"]) m.seed = Need<uint64_t>(root, path, "seed");
  if (root["turn_deg"]) {
    m.turn_deg = Need<double>(root, path, "turn_deg");
    if (!(m.turn_deg >= -180 && m.turn_deg <= 180))
      throw ParseError(path, root["turn_deg"].Mark().line + 1, "turn_deg must be in [-180, 180]");
  }
  if (root["relief_m"]) m.relief_m = Need<double>(root, path, "relief_m");
  if (const std::string why = TableOptions{m.width_m, m.background, m.relief_m}.Validate(); !why.empty())
    throw ParseError(path, 0, why);
  if (const std::string why = PoseRangeError(m.reference); !why.empty()) throw ParseError(path, 0, "reference: " + why);
  if (!(std::isfinite(m.object_box.x) && std::isfinite(m.object_box.y) && m.object_box.width > 0 &&
        m.object_box.height > 0 && m.object_box.width < 1e6 && m.object_box.height < 1e6 &&
        std::abs(m.object_box.x) < 1e6 && std::abs(m.object_box.y) < 1e6))
    throw ParseError(path, 0, "object_box must be [x, y, w, h] with w, h > 0 (texture pixels)");
  return m;
}

PlanarScene ManifestScene(const VsScene& sc) {
  if (!sc.has_manifest) throw DataError(sc.dir + ": no scene.yaml, so no scene to render");
  const VsSceneManifest& m = sc.manifest;
  const std::string texture_path = (fs::path(sc.dir) / m.texture).string();
  PlanarScene s = PlaceTexture(ReadImage(texture_path), m.object_box, m.kind, m.width_m, m.reference, m.background,
                               m.turn_deg);
  s.texture_path = texture_path;
  s.relief_m = m.relief_m;
  return s;
}

VsDataset LoadVsDataset(const std::string& root) {
  if (!fs::is_directory(root)) throw DataError(root + ": not a folder (make one with graspvs vs-dataset make)");
  VsDataset ds;
  ds.root = root;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && fs::exists(e.path() / "Labels.txt")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& d : dirs) {
    VsScene s;
    s.dir = d.string();
    s.name = d.filename().string();
    s.views = ReadVsLabels((d / "Labels.txt").string());
    if (s.views.empty()) throw DataError((d / "Labels.txt").string() + ": no views");
    if (fs::exists(d / "scene.yaml")) {
      s.has_manifest = true;
      s.manifest = ReadSceneManifest((d / "scene.yaml").string());
      for (VsView& v : s.views) {
        if (s.manifest.high.Contains(v.n)) v.set = PoseSet::kHigh;
        else if (s.manifest.mid.Contains(v.n)) v.set = PoseSet::kMid;
        else if (s.manifest.low.Contains(v.n)) v.set = PoseSet::kLow;
      }
    }
    for (size_t i = 0; i < s.views.size(); ++i)
      if (!fs::exists(s.ImagePath(static_cast<int>(i))))
        throw DataError(s.ImagePath(static_cast<int>(i)) + ": listed in Labels.txt but missing");
    ds.scenes.push_back(std::move(s));
  }
  if (ds.scenes.empty()) throw DataError(root + ": no scene folder (a subfolder with Labels.txt)");
  return ds;
}

int64_t PairCount(int64_t high, int64_t mid, int64_t low, int64_t all) {
  auto c2 = [](int64_t n) { return n * (n - 1) / 2; };
  return high * low + mid * low + c2(low) + c2(mid) + c2(all);
}

std::vector<VsPair> BuildPairs(const VsDataset& ds, uint64_t seed) {
  std::vector<VsPair> pairs;
  for (int32_t s = 0; s < static_cast<int32_t>(ds.scenes.size()); ++s) {
    const VsScene& sc = ds.scenes[s];
    std::vector<int32_t> by_set[4];
    for (int32_t i = 0; i < static_cast<int32_t>(sc.views.size()); ++i)
      by_set[static_cast<int>(sc.views[i].set)].push_back(i);
    const auto& high = by_set[0];
    const auto& mid = by_set[1];
    const auto& low = by_set[2];
    for (int32_t l : low) {
      for (int32_t h : high) pairs.push_back({s, l, h});
      for (int32_t m : mid) pairs.push_back({s, l, m});
    }
    for (const std::vector<int32_t>* set : std::array<const std::vector<int32_t>*, 3>{&low, &mid, &by_set[3]})
      for (size_t a = 0; a < set->size(); ++a)
        for (size_t b = a + 1; b < set->size(); ++b) {
          const int32_t i = (*set)[a], j = (*set)[b];
          const uint64_t k = (static_cast<uint64_t>(s) << 42) ^ (static_cast<uint64_t>(i) << 21) ^ j;
          const bool i_desired = Rng::Derive(seed, k) & 1;
          pairs.push_back({s, i_desired ? i : j, i_desired ? j : i});
        }
  }
  return pairs;
}

VsSplitMode VsSplitModeFromString(const std::string& s) {
  if (s == "pairs") return VsSplitMode::kPairs;
  if (s == "scenes") return VsSplitMode::kScenes;
  throw OptionError("data.split must be pairs or scenes for a VS model, got '" + s + "'");
}

std::string ToString(VsSplitMode m) { return m == VsSplitMode::kPairs ? "pairs" : "scenes"; }

std::string VsSplitOptions::Validate() const {
  if (!(train > 0 && val >= 0 && test >= 0)) return "data.train_fraction must be > 0 and the others >= 0";
  if (train + val + test > 1 + 1e-9) return "data.train_fraction + data.val_fraction + data.test_fraction must be <= 1";
  return "";
}

VsSplits SplitVsPairs(const VsDataset& ds, const std::vector<VsPair>& pairs, const VsSplitOptions& o) {
  VsSplits out;
  out.mode = o.mode;
  Rng rng(o.seed * 0x2545F4914F6CDD1Dull + 17);
  if (o.mode == VsSplitMode::kPairs) {
    std::vector<int64_t> order(pairs.size());
    std::iota(order.begin(), order.end(), 0);
    rng.Shuffle(order);
    const auto n = static_cast<int64_t>(pairs.size());
    const auto n_test = static_cast<int64_t>(std::llround(n * o.test));
    const auto n_val = static_cast<int64_t>(std::llround(n * o.val));
    const int64_t n_train = std::min<int64_t>(n - n_test - n_val, std::llround(n * o.train));
    for (int64_t i = 0; i < n; ++i) {
      const VsPair& p = pairs[order[i]];
      if (i < n_train) out.train.push_back(p);
      else if (i < n_train + n_val) out.val.push_back(p);
      else if (i < n_train + n_val + n_test) out.test.push_back(p);
    }
    return out;
  }
  const int S = static_cast<int>(ds.scenes.size());
  auto count = [S](double f) { return f > 0 ? std::max(1, static_cast<int>(std::lround(S * f))) : 0; };
  const int n_test = count(o.test), n_val = count(o.val);
  if (S - n_test - n_val < 1)
    throw OptionError("data.split scenes: " + std::to_string(S) + " scenes cannot give " +
                      std::to_string(n_test) + " test and " + std::to_string(n_val) +
                      " validation scenes and still train on one");
  std::vector<int> order(S);
  std::iota(order.begin(), order.end(), 0);
  rng.Shuffle(order);
  std::vector<int> role(S, 0);  // 0 train, 1 val, 2 test
  for (int i = 0; i < n_test; ++i) role[order[i]] = 2, out.test_scenes.push_back(ds.scenes[order[i]].name);
  for (int i = n_test; i < n_test + n_val; ++i) role[order[i]] = 1, out.val_scenes.push_back(ds.scenes[order[i]].name);
  for (const VsPair& p : pairs) (role[p.scene] == 0 ? out.train : role[p.scene] == 1 ? out.val : out.test).push_back(p);
  // The training pairs in a seeded order too, as the pairs mode gives them.
  rng.Shuffle(out.train);
  return out;
}

}  // namespace graspvs
