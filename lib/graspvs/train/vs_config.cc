#include "graspvs/train/vs_config.h"

namespace graspvs {

bool IsVsConfig(const Config& c) {
  return IsVsModelName(c.Get<std::string>("model.name"));
}

Pose6 ReadPoseKey(const Config& c, const std::string& key) {
  try {
    return ParsePose(c.Get<std::string>(key), key);
  } catch (const OptionError&) {
    throw c.Invalid(key, "must be 6 numbers 'x y z alpha beta gamma', got '" + c.Get<std::string>(key) + "'");
  }
}

VsMakeOptions ReadVsMakeOptions(const Config& c) {
  VsMakeOptions m;
  m.seed = c.Get<uint64_t>("seed");
  for (const std::string& item : c.GetList("scenes.textures")) {
    VsSceneSpec spec;
    try {
      spec = ParseSceneSpec(item);
    } catch (const OptionError& e) {
      throw c.Invalid("scenes.textures", std::string("items: ") + e.what());
    }
    m.scenes.push_back(spec);
  }
  if (m.scenes.empty()) throw c.Invalid("scenes.textures", "must list at least one photo");
  m.width_m = c.Get<double>("scenes.width_m");
  if (!(m.width_m > 0 && m.width_m < 100)) throw c.Invalid("scenes.width_m", "must be in (0, 100) m");
  m.background = c.Get<int>("scenes.background");
  if (m.background < 0 || m.background > 255) throw c.Invalid("scenes.background", "must be in [0, 255]");
  m.min_visible = c.Get<double>("scenes.min_visible");
  if (!(m.min_visible >= 0 && m.min_visible <= 1)) throw c.Invalid("scenes.min_visible", "must be in [0, 1]");

  m.camera.width = c.Get<int>("camera.width");
  m.camera.height = c.Get<int>("camera.height");
  m.camera.fx = c.Get<double>("camera.fx");
  m.camera.fy = c.Get<double>("camera.fy");
  m.camera.cx = c.Get<double>("camera.cx");
  m.camera.cy = c.Get<double>("camera.cy");
  c.Check(m.camera.Validate());

  m.poses.reference = ReadPoseKey(c, "poses.reference");
  const char* names[3] = {"high", "mid", "low"};
  for (int k = 0; k < 3; ++k) {
    const std::string count_key = std::string("poses.") + names[k];
    const std::string sd_key = count_key + "_sd";
    m.poses.count[k] = c.Get<int>(count_key);
    if (m.poses.count[k] < 0) throw c.Invalid(count_key, "must be >= 0");
    m.poses.sd[k] = ReadPoseKey(c, sd_key);
    for (double v : m.poses.sd[k])
      if (v < 0) throw c.Invalid(sd_key, "standard deviations must be >= 0");
  }
  if (m.poses.count[0] + m.poses.count[1] + m.poses.count[2] < 2 * static_cast<int>(m.scenes.size()))
    throw c.Invalid("poses.low", "poses.high + poses.mid + poses.low must give each scene at least 2 views");

  m.photo.brightness_sd = c.Get<double>("photometric.brightness_sd");
  m.photo.offset_sd = c.Get<double>("photometric.offset_sd");
  m.photo.shadow_probability = c.Get<double>("photometric.shadow_probability");
  m.photo.shadow_darkness = c.Get<double>("photometric.shadow_darkness");
  m.photo.noise_sd = c.Get<double>("photometric.noise_sd");
  m.photo.specular = c.Get<double>("photometric.specular");
  c.Check(m.photo.Validate());
  return m;
}

VsTrainConfig ReadVsTrainConfig(const Config& c) {
  VsTrainConfig v;
  v.seed = c.Get<uint64_t>("seed");
  v.data_root = c.Get<std::string>("data.root");
  if (v.data_root.empty()) throw c.Invalid("data.root", "must name a VS dataset folder");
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
  c.Check(v.split.Validate());

  v.model_name = c.Get<std::string>("model.name");
  v.model.width = c.Get<int>("model.width");
  v.model.height = c.Get<int>("model.height");
  v.model.dropout = c.Get<double>("model.dropout");
  v.model.corr_max_displacement = c.Get<int>("model.corr_max_displacement");
  v.model.corr_stride = c.Get<int>("model.corr_stride");
  c.Check(v.model.Validate());
  v.scale = {c.Get<double>("model.linear_scale"), c.Get<double>("model.angular_scale")};
  if (!(v.scale[0] > 0)) throw c.Invalid("model.linear_scale", "must be > 0");
  if (!(v.scale[1] > 0)) throw c.Invalid("model.angular_scale", "must be > 0");

  v.optim = ReadOptimOptions(c);
  v.train = ReadTrainOptions(c);
  v.loss = c.Get<std::string>("train.loss");
  if (v.loss != "mse" && v.loss != "relative") throw c.Invalid("train.loss", "must be mse or relative, got '" + v.loss + "'");
  v.loss_floor = c.Get<double>("train.loss_floor");
  if (!(v.loss_floor > 0)) throw c.Invalid("train.loss_floor", "must be > 0");

  v.latency_runs = c.Get<int>("eval.latency_runs");
  if (v.latency_runs < 1) throw c.Invalid("eval.latency_runs", "must be >= 1");
  v.eval_max_pairs = c.Get<int64_t>("eval.max_pairs");
  if (v.eval_max_pairs < 0) throw c.Invalid("eval.max_pairs", "must be >= 0");
  v.val_max_pairs = c.Get<int64_t>("eval.val_max_pairs");
  if (v.val_max_pairs < 0) throw c.Invalid("eval.val_max_pairs", "must be >= 0");
  return v;
}

}  // namespace graspvs
