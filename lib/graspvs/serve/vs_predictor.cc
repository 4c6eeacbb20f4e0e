#include "graspvs/serve/vs_predictor.h"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/data/grasp_batches.h"
#include "graspvs/models/grasp_net.h"
#include "graspvs/models/tensor_io.h"
#include "graspvs/serve/runtime.h"
#include "graspvs/serve/vs_engine.h"
#include "graspvs/serve/vs_predictor_internal.h"

namespace graspvs {

VsPredictor::VsPredictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VsPredictor::~VsPredictor() = default;
VsPredictor::VsPredictor(VsPredictor&&) noexcept = default;
VsPredictor& VsPredictor::operator=(VsPredictor&&) noexcept = default;

VsPredictor MakeVsPredictor(std::shared_ptr<VsNetImpl> model, const std::string& name, const VsNetOptions& options,
                            bool fast, const std::array<double, 2>& scale) {
  model->eval();
  auto impl = std::make_unique<VsPredictor::Impl>();
  impl->model = model;
  impl->options = options;
  impl->name = name;
  impl->scale = scale;
  if (fast)
    impl->forward = CompileVsNet(model);
  else
    impl->forward = [model](const torch::Tensor& d, const torch::Tensor& c) { return model->forward(d, c); };
  return VsPredictor(std::move(impl));
}

VsPredictor VsPredictor::Untrained(const std::string& name, const VsNetOptions& options, bool fast) {
  torch::manual_seed(0);
  return MakeVsPredictor(VsModels().Build(name, options), name, options, fast);
}

const std::string& VsPredictor::name() const { return impl_->name; }
const VsNetOptions& VsPredictor::options() const { return impl_->options; }
const std::string& VsPredictor::checkpoint() const { return impl_->checkpoint; }
int64_t VsPredictor::parameters() const { return CountTrainable(*impl_->model); }

std::vector<std::array<double, 6>> VsPredictor::PredictInputs(const float* desired_nhwc, const float* current_nhwc,
                                                              int n) {
  torch::InferenceMode guard;
  UseTorchThreadsHere();
  const int w = impl_->options.width, h = impl_->options.height;
  const torch::Tensor v =
      impl_->forward(InputTensor(desired_nhwc, n, h, w), InputTensor(current_nhwc, n, h, w)).contiguous();
  TORCH_CHECK(v.dim() == 2 && v.size(0) == n && v.size(1) == 6, impl_->name, ": output of shape ", v.sizes());
  if (!torch::isfinite(v).all().item<bool>())
    throw Error((impl_->checkpoint.empty() ? impl_->name : impl_->checkpoint) +
                ": the network's output is not finite for this input");
  return VelocitiesFromOutput(v, impl_->scale);
}

std::array<double, 6> VsPredictor::Predict(const cv::Mat& desired_bgr, const cv::Mat& current_bgr) {
  const int w = impl_->options.width, h = impl_->options.height;
  std::vector<float> input[2];
  const cv::Mat* images[2] = {&desired_bgr, &current_bgr};
  for (int i = 0; i < 2; ++i) {
    const cv::Mat& im = *images[i];
    if (im.empty() || im.type() != CV_8UC3)
      throw Error(std::string(i == 0 ? "desired" : "current") + " image: expected 8-bit BGR, got " +
                  (im.empty() ? "an empty image" : "OpenCV type " + std::to_string(im.type())));
    cv::Mat sized = im;
    // INTER_AREA: the average over each target pixel's footprint, the right filter for shrinking.
    if (im.cols != w || im.rows != h) cv::resize(im, sized, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    input[i].resize(static_cast<size_t>(w) * h * 3);
    ImageToInput(sized, input[i].data());
  }
  return PredictInputs(input[0].data(), input[1].data(), 1)[0];
}

double VsPredictor::MedianLatencyMs(int runs) {
  const size_t size = static_cast<size_t>(impl_->options.width) * impl_->options.height * 3;
  const std::vector<float> desired(size, 0.1f), current(size, -0.1f);
  for (int i = 0; i < 5; ++i) PredictInputs(desired.data(), current.data(), 1);  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < std::max(1, runs); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    PredictInputs(desired.data(), current.data(), 1);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace graspvs
