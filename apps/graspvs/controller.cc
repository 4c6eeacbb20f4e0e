#include "controller.h"

#include "graspvs/common/error.h"

namespace graspvs::app {

VsController MakeController(const SimConfig& sim, const std::string& vs_checkpoint,
                            std::unique_ptr<VsPredictor>* holder) {
  if (sim.controller == "pbvs") return PbvsController();
  if (vs_checkpoint.empty()) throw OptionError("servo.controller cnn needs --vs-checkpoint RUN (or --controller pbvs)");
  *holder = std::make_unique<VsPredictor>(VsPredictor::FromCheckpoint(vs_checkpoint));
  VsPredictor* vs = holder->get();
  VsController cnn = [vs](const cv::Mat& desired, const cv::Mat& current, const Eigen::Isometry3d&) {
    const auto v = vs->Predict(desired, current);
    return Twist(Eigen::Map<const Twist>(v.data()));
  };
  return sim.antisymmetric ? Antisymmetrized(std::move(cnn)) : cnn;
}

}  // namespace graspvs::app
