#include "graspvs/serve/grasp_predictor.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "graspvs/common/error.h"

#include "graspvs/data/grasp_batches.h"
#include "graspvs/data/grasp_codec.h"
#include "graspvs/models/checkpoint.h"
#include "graspvs/models/tensor_io.h"
#include "graspvs/serve/grasp_engine.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/serve/grasp_predictor_internal.h"
#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/config/vs_config.h"

namespace graspvs {

nlohmann::json GraspRectJson(const GraspRect& r) {
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& q : ToCorners(r)) corners.push_back({q.x, q.y});
  return {{"x", r.x}, {"y", r.y}, {"w", r.w}, {"h", r.h}, {"theta_deg", r.theta * 180.0 / M_PI}, {"corners", corners}};
}

GraspPredictor::GraspPredictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GraspPredictor::~GraspPredictor() = default;
GraspPredictor::GraspPredictor(GraspPredictor&&) noexcept = default;
GraspPredictor& GraspPredictor::operator=(GraspPredictor&&) noexcept = default;

GraspPredictor PlainPredictor(GraspNet model, const CropOptions& crop, const GraspTargetCodec& codec) {
  auto impl = std::make_unique<GraspPredictor::Impl>();
  impl->model = model;
  impl->crop = crop;
  impl->codec = codec;
  impl->codec.size = crop.out_size;
  impl->forward = [model](const torch::Tensor& x) mutable { return model->forward(x); };
  return GraspPredictor(std::move(impl));
}

GraspPredictor GraspPredictor::FromCheckpoint(const std::string& path_or_run, bool fast) {
  if (const auto members = EnsembleMembers(path_or_run); !members.empty()) return FromCheckpoints(members, fast);
  const std::string path = ResolveCheckpoint(path_or_run);
  // The checkpoint's own config says how to rebuild the model.
  CheckpointFile file = OpenCheckpoint(path);
  const Config cfg = Config::FromYaml(CheckpointConfig(file), path + " (stored config)");
  if (IsVsConfig(cfg))
    throw OptionError(path + ": a " + cfg.Get<std::string>("model.name") +
                      " checkpoint (a visual-servoing model), not a grasp CNN's: give it to servo or grasp-bench "
                      "as --vs-checkpoint (eval --run takes its run folder)");
  const GraspTrainConfig g = ReadGraspConfig(cfg);
  GraspNet model = GraspModels().Build(g.model.name, g.model);
  LoadCheckpointWeights(file, *model);
  model->eval();
  GraspPredictor p = PlainPredictor(model, g.crop, g.codec);
  p.impl_->checkpoint = path;
  p.impl_->tta = g.predict;
  if (fast) p.impl_->forward = CompileGraspNet(model);
  return p;
}

GraspPredictor GraspPredictor::FromCheckpoints(const std::vector<std::string>& paths, bool fast) {
  if (paths.empty()) throw OptionError("an ensemble needs at least one checkpoint");
  GraspPredictor first = FromCheckpoint(paths[0], fast);
  if (paths.size() == 1) return first;
  std::vector<std::function<torch::Tensor(const torch::Tensor&)>> forwards{first.impl_->forward};
  for (size_t i = 1; i < paths.size(); ++i) {
    GraspPredictor m = FromCheckpoint(paths[i], fast);
    const CropOptions &a = first.impl_->crop, &b = m.impl_->crop;
    const GraspTargetCodec &ca = first.impl_->codec, &cb = m.impl_->codec;
    if (a.window != b.window || a.out_size != b.out_size || ca.angle != cb.angle || ca.hypotheses != cb.hypotheses)
      throw OptionError(m.impl_->checkpoint + ": an ensemble's members share crop.window, crop.out_size, " +
                        "model.angle and model.hypotheses; it differs from " + first.impl_->checkpoint);
    first.impl_->more.push_back(m.impl_->model);
    forwards.push_back(m.impl_->forward);
  }
  first.impl_->forward = [forwards](const torch::Tensor& x) {
    torch::Tensor sum = forwards[0](x);
    for (size_t i = 1; i < forwards.size(); ++i) sum = sum + forwards[i](x);
    return sum / static_cast<double>(forwards.size());
  };
  return first;
}

GraspPredictor GraspPredictor::Untrained(bool fast) {
  const GraspTrainConfig g = ReadGraspConfig(Config::Defaults());
  torch::manual_seed(g.seed);
  GraspNet model = GraspModels().Build(g.model.name, g.model);
  model->eval();
  GraspPredictor p = PlainPredictor(model, g.crop, g.codec);
  if (fast) p.impl_->forward = CompileGraspNet(model);
  return p;
}

const CropOptions& GraspPredictor::crop() const { return impl_->crop; }
const GraspTargetCodec& GraspPredictor::codec() const { return impl_->codec; }
const TestTimeAugment& GraspPredictor::test_time() const { return impl_->tta; }
void GraspPredictor::SetTestTime(const TestTimeAugment& t) {
  if (const std::string why = t.Validate(); !why.empty()) throw OptionError(why);
  impl_->tta = t;
}
int GraspPredictor::members() const { return 1 + static_cast<int>(impl_->more.size()); }
int64_t GraspPredictor::parameters() const {
  int64_t n = CountTrainable(*impl_->model);
  for (const GraspNet& m : impl_->more) n += CountTrainable(*m);
  return n;
}
const std::string& GraspPredictor::checkpoint() const { return impl_->checkpoint; }

std::vector<GraspRect> GraspPredictor::PredictInputs(const float* nhwc, int n,
                                                     std::vector<float>* raw) {
  torch::InferenceMode guard;
  UseTorchThreadsHere();
  const int side = impl_->crop.out_size;
  const torch::Tensor out = impl_->forward(InputTensor(nhwc, n, side, side)).contiguous();
  const float* v = out.data_ptr<float>();
  const int d = impl_->codec.Outputs();
  TORCH_CHECK(out.size(1) == d, "grasp predictor: the network gives ", out.size(1), " outputs, its codec reads ", d);
  for (int64_t i = 0; i < static_cast<int64_t>(n) * d; ++i)
    if (!std::isfinite(v[i]))
      throw Error((impl_->checkpoint.empty() ? std::string("grasp network") : impl_->checkpoint) +
                  ": the network's output is not finite for this input");
  std::vector<GraspRect> rects;
  for (int i = 0; i < n; ++i) rects.push_back(impl_->codec.DecodeBest(v + d * i));
  if (raw) raw->assign(v, v + d * n);
  return rects;
}

GraspRect GraspPredictor::Predict(const cv::Mat& bgr) {
  const CropOptions& crop = impl_->crop;
  const InputWindow w = CentredWindow(bgr.cols, bgr.rows, crop);
  const size_t per = static_cast<size_t>(crop.out_size) * crop.out_size * 3;
  const cv::Mat window = CutWindow(bgr, w, crop);
  if (impl_->tta.Views() == 1) {
    std::vector<float> input(per);
    ImageToInput(window, input.data());
    return WindowToImage(PredictInputs(input.data(), 1)[0], w, crop);
  }
  std::vector<std::array<double, 6>> maps;
  const std::vector<cv::Mat> views = TestTimeViews(window, impl_->tta, &maps);
  std::vector<float> input(per * views.size());
  for (size_t i = 0; i < views.size(); ++i) ImageToInput(views[i], input.data() + per * i);
  const auto rects = PredictInputs(input.data(), static_cast<int>(views.size()));
  return WindowToImage(MergeTestTimeViews(rects, maps), w, crop);
}

double GraspPredictor::MedianLatencyMs(int runs) {
  const int side = impl_->crop.out_size;
  const int views = impl_->tta.Views();  // one prediction's forward: all its views in one batch
  std::vector<float> input(static_cast<size_t>(side) * side * 3 * views, 0.1f);
  for (int i = 0; i < 5; ++i) PredictInputs(input.data(), views);  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    PredictInputs(input.data(), views);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace graspvs
