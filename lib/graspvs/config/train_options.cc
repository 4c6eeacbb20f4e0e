#include "graspvs/config/train_options.h"

namespace graspvs {

bool IsDeviceName(const std::string& name) {
  if (name == "cpu" || name == "cuda") return true;
  if (name.rfind("cuda:", 0) != 0 || name.size() == 5 || name.size() > 7) return false;
  for (size_t i = 5; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  return true;
}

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
  if (select != "val" && select != "last") return "train.select must be val or last, not '" + select + "'";
  if (!(collective_timeout_s > 0)) return "train.collective_timeout_s must be > 0";
  if (!IsDeviceName(device)) return "train.device must be cpu, cuda or cuda:N, not '" + device + "'";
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
  t.select = c.Get<std::string>("train.select");
  t.collective_timeout_s = c.Get<double>("train.collective_timeout_s");
  t.init = c.Get<std::string>("train.init");
  t.device = c.Get<std::string>("train.device");
  const std::string precision = c.Get<std::string>("train.precision");
  if (!ParsePrecision(precision, &t.precision))
    throw c.Invalid("train.precision", "must be float32, bfloat16 or auto, not '" + precision + "'");
  c.Check(t.Validate());
  return t;
}

AugmentOptions ReadAugmentOptions(const Config& c) {
  AugmentOptions a;
  a.rotation_deg = c.Get<double>("augment.rotation_deg");
  a.scale_min = c.Get<double>("augment.scale_min");
  a.scale_max = c.Get<double>("augment.scale_max");
  a.flip = c.Get<bool>("augment.flip");
  a.shift_px = c.Get<double>("augment.shift_px");
  a.brightness = c.Get<double>("augment.brightness");
  a.contrast = c.Get<double>("augment.contrast");
  a.saturation = c.Get<double>("augment.saturation");
  a.channel_shuffle = c.Get<bool>("augment.channel_shuffle");
  a.invert = c.Get<double>("augment.invert");
  c.Check(a.Validate());
  return a;
}

}  // namespace graspvs
