#include "graspvs/config/grasp_config.h"

#include <utility>

namespace graspvs {

std::string EvalOptions::Validate() const {
  if (!(rule.max_angle_deg > 0 && rule.max_angle_deg <= 90))
    return "eval.max_angle_deg must be in (0, 90]";
  if (!(rule.min_jaccard >= 0 && rule.min_jaccard < 1)) return "eval.min_jaccard must be in [0, 1)";
  if (overlays < 0) return "eval.overlays must be >= 0";
  if (latency_runs < 1) return "eval.latency_runs must be >= 1";
  return "";
}

std::string GraspTrainConfig::Validate() const {
  if (data_root.empty()) return "data.root must name a Cornell-format folder";
  for (const std::string& why : {split.Validate(), crop.Validate(), model.Validate(), augment.Validate(),
                                 predict.Validate(), optim.Validate(), train.Validate()})
    if (!why.empty()) return why;
  if (model.input_size != crop.out_size) return "model.input_size must equal crop.out_size";
  if (loss != "mse" && loss != "l1") return "train.loss must be mse or l1 for the grasp CNN (relative is for VS models)";
  if (target != "fixed" && target != "nearest" && target != "central")
    return "train.target must be fixed, nearest or central";
  for (const auto& [key, w] : {std::pair<const char*, double>{"weight_position", weight_position},
                                {"weight_size", weight_size}, {"weight_angle", weight_angle}})
    if (!(w > 0 && w <= 1e6)) return std::string("train.") + key + " must be in (0, 1e6]";
  if (!(hypothesis_relax >= 0 && hypothesis_relax < 1)) return "train.hypothesis_relax must be in [0, 1)";
  if (!(hypothesis_score_weight > 0 && hypothesis_score_weight <= 100))
    return "train.hypothesis_score_weight must be in (0, 100]";
  if (hypothesis_assign != "winner" && hypothesis_assign != "cell") return "train.hypothesis_assign must be winner or cell";
  if (hypothesis_assign == "cell" && model.hypotheses > 1 && HypothesesGrid(model.hypotheses) == 0)
    return "train.hypothesis_assign cell needs model.hypotheses a square (4, 9 or 16), not " +
           std::to_string(model.hypotheses);
  if (!(hypothesis_score_quality >= 0 && hypothesis_score_quality <= 10))
    return "train.hypothesis_score_quality must be in [0, 10] (0: a cell's score says whether it holds a grasp's centre)";
  if (hypothesis_score_quality > 0 && hypothesis_assign != "cell")
    return "train.hypothesis_score_quality needs train.hypothesis_assign cell";
  if (!(hypothesis_cover >= 0 && hypothesis_cover <= 4))
    return "train.hypothesis_cover must be in [0, 4] (0: off; f: the share of a rectangle that covers cells)";
  if (hypothesis_cover > 0 && hypothesis_assign != "cell")
    return "train.hypothesis_cover needs train.hypothesis_assign cell";
  if (ensemble < 1 || ensemble > 16) return "train.ensemble must be in [1, 16] (1: one model)";
  if (model.name == "grasp_fcn" && hypothesis_assign != "cell")
    return "train.hypothesis_assign must be cell for grasp_fcn (each of its cells trains toward the grasps centred in it)";
  return eval.Validate();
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

  g.crop.window = c.Get<int>("crop.window");
  g.crop.out_size = c.Get<int>("crop.out_size");
  g.crop.stride = c.Get<double>("crop.stride");
  g.crop.seed = g.seed;

  g.model.name = c.Get<std::string>("model.name");
  g.model.dropout = c.Get<double>("model.dropout");
  g.model.input_size = g.crop.out_size;
  g.model.angle = c.Get<std::string>("model.angle");
  g.model.hypotheses = c.Get<int>("model.hypotheses");
  g.model.angle_anchors = c.Get<int>("model.angle_anchors");
  g.model.head_channels = c.Get<int>("model.head_channels");
  g.model.head_layers = c.Get<int>("model.head_layers");

  g.augment = ReadAugmentOptions(c);

  g.predict.rotations = c.Get<int>("predict.rotations");
  g.predict.mirror = c.Get<bool>("predict.mirror");

  g.optim = ReadOptimOptions(c);
  g.train = ReadTrainOptions(c);
  g.loss = c.Get<std::string>("train.loss");
  g.target = c.Get<std::string>("train.target");
  g.weight_position = c.Get<double>("train.weight_position");
  g.weight_size = c.Get<double>("train.weight_size");
  g.weight_angle = c.Get<double>("train.weight_angle");
  g.hypothesis_relax = c.Get<double>("train.hypothesis_relax");
  g.hypothesis_score_weight = c.Get<double>("train.hypothesis_score_weight");
  g.hypothesis_assign = c.Get<std::string>("train.hypothesis_assign");
  g.hypothesis_score_quality = c.Get<double>("train.hypothesis_score_quality");
  g.hypothesis_cover = c.Get<double>("train.hypothesis_cover");
  g.ensemble = c.Get<int>("train.ensemble");

  g.eval.rule.max_angle_deg = c.Get<double>("eval.max_angle_deg");
  g.eval.rule.min_jaccard = c.Get<double>("eval.min_jaccard");
  g.eval.overlays = c.Get<int>("eval.overlays");
  g.eval.latency_runs = c.Get<int>("eval.latency_runs");
  c.Check(g.Validate());
  // Derived, once valid: how the outputs are read (model.angle gave a known name).
  g.codec = {static_cast<double>(g.crop.out_size), GraspAngleFromString(g.model.angle), g.model.Rectangles()};
  return g;
}

}  // namespace graspvs
