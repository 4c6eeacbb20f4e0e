#include "graspvs/config/vs_config.h"

namespace graspvs {

bool IsVsConfig(const Config& c) {
  return IsVsModelName(c.Get<std::string>("model.name"));
}

Pose6 ReadPoseKey(const Config& c, const std::string& key) {
  Pose6 p;
  try {
    p = ParsePose(c.Get<std::string>(key), key);
  } catch (const OptionError&) {
    throw c.Invalid(key, "must be 6 numbers 'x y z alpha beta gamma', got '" + c.Get<std::string>(key) + "'");
  }
  if (const std::string why = PoseRangeError(p); !why.empty()) throw c.Invalid(key, "is out of range: " + why);
  return p;
}

CameraIntrinsics ReadCameraOptions(const Config& c) {
  CameraIntrinsics k;
  k.width = c.Get<int>("camera.width");
  k.height = c.Get<int>("camera.height");
  k.fx = c.Get<double>("camera.fx");
  k.fy = c.Get<double>("camera.fy");
  k.cx = c.Get<double>("camera.cx");
  k.cy = c.Get<double>("camera.cy");
  c.Check(k.Validate());
  return k;
}

PhotometricOptions ReadPhotometricOptions(const Config& c) {
  PhotometricOptions p;
  p.brightness_sd = c.Get<double>("photometric.brightness_sd");
  p.offset_sd = c.Get<double>("photometric.offset_sd");
  p.shadow_probability = c.Get<double>("photometric.shadow_probability");
  p.shadow_darkness = c.Get<double>("photometric.shadow_darkness");
  p.noise_sd = c.Get<double>("photometric.noise_sd");
  p.specular = c.Get<double>("photometric.specular");
  c.Check(p.Validate());
  return p;
}

TableOptions ReadTableOptions(const Config& c) {
  TableOptions t;
  t.width_m = c.Get<double>("scenes.width_m");
  t.background = c.Get<int>("scenes.background");
  t.relief_m = c.Get<double>("scenes.relief_m");
  c.Check(t.Validate());
  return t;
}

VsMakeOptions ReadVsMakeOptions(const Config& c) {
  VsMakeOptions m;
  m.seed = c.Get<uint64_t>("seed");
  for (const std::string& item : c.GetList("scenes.textures")) {
    try {
      m.scenes.push_back(ParseSceneSpec(item));
    } catch (const OptionError& e) {
      throw c.Invalid("scenes.textures", std::string("items: ") + e.what());
    }
  }
  const int leaves = c.Get<int>("scenes.leaves");
  if (leaves < 0 || leaves > 100000) throw c.Invalid("scenes.leaves", "must be in [0, 100000]");
  for (int k = 0; k < leaves; ++k) m.scenes.push_back({SceneKind::kLeaves, std::to_string(k)});
  m.table = ReadTableOptions(c);
  m.min_visible = c.Get<double>("scenes.min_visible");
  m.camera = ReadCameraOptions(c);
  m.poses.reference = ReadPoseKey(c, "poses.reference");
  const char* names[3] = {"high", "mid", "low"};
  for (int k = 0; k < 3; ++k) {
    const std::string count_key = std::string("poses.") + names[k];
    m.poses.count[k] = c.Get<int>(count_key);
    m.poses.sd[k] = ReadPoseKey(c, count_key + "_sd");
    m.poses.orbit_deg[k] = c.Get<double>(count_key + "_orbit_deg");
  }
  m.photo = ReadPhotometricOptions(c);
  SceneVariation& v = m.vary;
  v.copies = c.Get<int>("scenes.copies");
  v.height_min = c.Get<double>("scenes.vary_height_min");
  v.height_max = c.Get<double>("scenes.vary_height_max");
  v.width_min = c.Get<double>("scenes.vary_width_min");
  v.width_max = c.Get<double>("scenes.vary_width_max");
  v.turn_deg = c.Get<double>("scenes.vary_turn_deg");
  v.tilt_sd_deg = c.Get<double>("scenes.vary_tilt_deg");
  v.crop = c.Get<double>("scenes.vary_crop");
  v.mirror = c.Get<double>("scenes.vary_mirror");
  v.colour_sd = c.Get<double>("scenes.vary_colour_sd");
  v.extra_object = c.Get<double>("scenes.vary_extra_object");
  v.shift_m = c.Get<double>("scenes.vary_shift");
  v.reference_visible = c.Get<double>("scenes.vary_reference_visible");
  v.relief_min = c.Get<double>("scenes.vary_relief_min");
  v.relief_max = c.Get<double>("scenes.vary_relief_max");
  c.Check(m.Validate());
  return m;
}

std::string VsTrainConfig::Validate() const {
  if (data_root.empty()) return "data.root must name a VS dataset folder";
  for (const std::string& why : {split.Validate(), model.Validate()})
    if (!why.empty()) return why;
  if (!IsVsModelName(model_name)) return "model.name must be vs1, vs2, vs3 or vs4";
  if (model.fine_grid && model_name != "vs1")
    return "model.fine_grid is for vs1 only (Models 2-4 have no pool after conv3 to drop), not " + model_name;
  if (!(scale[0] > 0)) return "model.linear_scale must be > 0";
  if (!(scale[1] > 0)) return "model.angular_scale must be > 0";
  for (const std::string& why : {optim.Validate(), train.Validate()})
    if (!why.empty()) return why;
  if (loss != "mse" && loss != "relative") return "train.loss must be mse or relative, got '" + loss + "'";
  if (!(loss_floor > 0)) return "train.loss_floor must be > 0";
  if (const std::string why = augment.Validate(); !why.empty()) return why;
  if (augment.rotation_deg != 0)
    return "augment.rotation_deg must be 0 for a VS model (a pair is mirrored by augment.flip, not turned)";
  if (augment.shift_px != 0)
    return "augment.shift_px must be 0 for a VS model (a shifted view is another camera)";
  if (augment.scale_min != 1 || augment.scale_max != 1)
    return "augment.scale_min and augment.scale_max must be 1 for a VS model (a scaled view is another camera)";
  if (latency_runs < 1) return "eval.latency_runs must be >= 1";
  if (eval_max_pairs < 0) return "eval.max_pairs must be >= 0";
  if (val_max_pairs < 0) return "eval.val_max_pairs must be >= 0";
  return "";
}

VsTrainConfig ReadVsTrainConfig(const Config& c) {
  VsTrainConfig v;
  v.seed = c.Get<uint64_t>("seed");
  v.data_root = c.Get<std::string>("data.root");
  try {
    v.split.mode = VsSplitModeFromString(c.Get<std::string>("data.split"));
  } catch (const OptionError&) {
    throw c.Invalid("data.split", "must be pairs or scenes for a VS model (model.name " +
                                      c.Get<std::string>("model.name") + ")");
  }
  v.split.train = c.Get<double>("data.train_fraction");
  v.split.val = c.Get<double>("data.val_fraction");
  v.split.test = c.Get<double>("data.test_fraction");
  v.split.seed = v.seed;

  v.model_name = c.Get<std::string>("model.name");
  v.model.width = c.Get<int>("model.width");
  v.model.height = c.Get<int>("model.height");
  v.model.dropout = c.Get<double>("model.dropout");
  v.model.corr_max_displacement = c.Get<int>("model.corr_max_displacement");
  v.model.corr_stride = c.Get<int>("model.corr_stride");
  v.model.fine_grid = c.Get<bool>("model.fine_grid");
  v.scale = {c.Get<double>("model.linear_scale"), c.Get<double>("model.angular_scale")};

  v.optim = ReadOptimOptions(c);
  v.train = ReadTrainOptions(c);
  v.loss = c.Get<std::string>("train.loss");
  v.loss_floor = c.Get<double>("train.loss_floor");
  v.augment = ReadAugmentOptions(c);
  v.latency_runs = c.Get<int>("eval.latency_runs");
  v.eval_max_pairs = c.Get<int64_t>("eval.max_pairs");
  v.val_max_pairs = c.Get<int64_t>("eval.val_max_pairs");
  c.Check(v.Validate());
  return v;
}

}  // namespace graspvs
