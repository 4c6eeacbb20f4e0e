// VsPredictor::FromCheckpoint: kept apart from vs_predictor.cc so that serving code that never
// reads configs does not depend on config/.
#include "graspvs/serve/vs_predictor.h"
#include "graspvs/serve/vs_predictor_internal.h"
#include "graspvs/models/checkpoint.h"
#include "graspvs/config/config.h"
#include "graspvs/config/vs_config.h"

namespace graspvs {

VsPredictor VsPredictor::FromCheckpoint(const std::string& path_or_run, bool fast) {
  const std::string path = ResolveCheckpoint(path_or_run);
  CheckpointFile file = OpenCheckpoint(path);
  const Config cfg = Config::FromYaml(CheckpointConfig(file), path + " (stored config)");
  if (!IsVsConfig(cfg))
    throw OptionError(path + ": a " + cfg.Get<std::string>("model.name") + " checkpoint, not a VS model's");
  const VsTrainConfig v = ReadVsTrainConfig(cfg);
  std::shared_ptr<VsNetImpl> model = VsModels().Build(v.model_name, v.model);
  LoadCheckpointWeights(file, *model);
  VsPredictor p = MakeVsPredictor(model, v.model_name, v.model, fast, v.scale);
  p.impl_->checkpoint = path;
  return p;
}

}  // namespace graspvs
