#include "graspvs/train/grasp_config.h"

namespace graspvs {

std::string OptimOptions::Validate() const {
  if (name != "nadam" && name != "adam") return "optim.name must be nadam or adam";
  if (!(lr > 0)) return "optim.lr must be > 0";
  if (!(beta1 >= 0 && beta1 < 1)) return "optim.beta1 must be in [0, 1)";
  if (!(beta2 >= 0 && beta2 < 1)) return "optim.beta2 must be in [0, 1)";
  if (!(eps > 0)) return "optim.eps must be > 0";
  if (!(schedule_decay >= 0)) return "optim.schedule_decay must be >= 0";
  if (lr_schedule != "constant" && lr_schedule != "cosine") return "optim.lr_schedule must be constant or cosine";
  return "";
}

std::string TrainOptions::Validate() const {
  if (epochs < 1) return "train.epochs must be >= 1";
  if (batch_size < 1) return "train.batch_size must be >= 1";
  if (max_steps < 0) return "train.max_steps must be >= 0";
  if (loader_workers < 1) return "train.loader_workers must be >= 1";
  if (log_every < 1) return "train.log_every must be >= 1";
  if (checkpoint_every < 0) return "train.checkpoint_every must be >= 0";
  return "";
}

std::string EvalOptions::Validate() const {
  if (!(rule.max_angle_deg > 0 && rule.max_angle_deg <= 90))
    return "eval.max_angle_deg must be in (0, 90]";
  if (!(rule.min_jaccard >= 0 && rule.min_jaccard < 1)) return "eval.min_jaccard must be in [0, 1)";
  if (overlays < 0) return "eval.overlays must be >= 0";
  if (latency_runs < 1) return "eval.latency_runs must be >= 1";
  return "";
}

OptimOptions ReadOptimOptions(const Config& c) {
  OptimOptions o;
  o.name = c.Get<std::string>("optim.name");
  o.lr = c.Get<double>("optim.lr");
  o.beta1 = c.Get<double>("optim.beta1");
  o.beta2 = c.Get<double>("optim.beta2");
  o.eps = c.Get<double>("optim.eps");
  o.schedule_decay = c.Get<double>("optim.schedule_decay");
  o.lr_schedule = c.Get<std::string>("optim.lr_schedule");
  c.Check(o.Validate());
  return o;
}

TrainOptions ReadTrainOptions(const Config& c) {
  TrainOptions t;
  t.epochs = c.Get<int>("train.epochs");
  t.batch_size = c.Get<int>("train.batch_size");
  t.max_steps = c.Get<int64_t>("train.max_steps");
  t.loader_workers = c.Get<int>("train.loader_workers");
  t.log_every = c.Get<int>("train.log_every");
  t.checkpoint_every = c.Get<int64_t>("train.checkpoint_every");
  c.Check(t.Validate());
  return t;
}

GraspTrainConfig ReadGraspConfig(const Config& c) {
  GraspTrainConfig g;
  g.seed = c.Get<uint64_t>("seed");
  g.data_root = c.Get<std::string>("data.root");
  g.split_file = c.Get<std::string>("data.split_file");
  try {
    g.split.mode = SplitModeFromString(c.Get<std::string>("data.split"));
  } catch (const OptionError& e) {
    throw c.Invalid("data.split", "must be iw or ow");
  }
  g.split.train = c.Get<double>("data.train_fraction");
  g.split.val = c.Get<double>("data.val_fraction");
  g.split.test = c.Get<double>("data.test_fraction");
  g.split.seed = g.seed;
  c.Check(g.split.Validate());
  if (g.data_root.empty()) throw c.Invalid("data.root", "must name a Cornell-format folder");

  g.crop.window = c.Get<int>("crop.window");
  g.crop.out_size = c.Get<int>("crop.out_size");
  g.crop.stride = c.Get<double>("crop.stride");
  g.crop.seed = g.seed;
  c.Check(g.crop.Validate());

  g.model.name = c.Get<std::string>("model.name");
  g.model.dropout = c.Get<double>("model.dropout");
  g.model.input_size = g.crop.out_size;
  g.model.angle = c.Get<std::string>("model.angle");
  c.Check(g.model.Validate());
  g.codec = {static_cast<double>(g.crop.out_size), GraspAngleFromString(g.model.angle)};

  g.augment.rotation_deg = c.Get<double>("augment.rotation_deg");
  g.augment.scale_min = c.Get<double>("augment.scale_min");
  g.augment.scale_max = c.Get<double>("augment.scale_max");
  g.augment.flip = c.Get<bool>("augment.flip");
  g.augment.brightness = c.Get<double>("augment.brightness");
  g.augment.contrast = c.Get<double>("augment.contrast");
  g.augment.saturation = c.Get<double>("augment.saturation");
  c.Check(g.augment.Validate());

  g.optim = ReadOptimOptions(c);

  g.train = ReadTrainOptions(c);
  if (c.Get<std::string>("train.loss") != "mse")
    throw c.Invalid("train.loss", "must be mse for the grasp CNN (relative is for VS models)");
  g.target = c.Get<std::string>("train.target");
  if (g.target != "fixed" && g.target != "nearest") throw c.Invalid("train.target", "must be fixed or nearest");

  g.eval.rule.max_angle_deg = c.Get<double>("eval.max_angle_deg");
  g.eval.rule.min_jaccard = c.Get<double>("eval.min_jaccard");
  g.eval.overlays = c.Get<int>("eval.overlays");
  g.eval.latency_runs = c.Get<int>("eval.latency_runs");
  c.Check(g.eval.Validate());
  return g;
}

}  // namespace graspvs
