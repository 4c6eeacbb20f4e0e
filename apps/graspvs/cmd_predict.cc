#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "graspvs/data/image_io.h"
#include "graspvs/common/error.h"
#include "graspvs/viz/overlay.h"
#include "graspvs/serve/grasp_predictor.h"

namespace graspvs::app {

void RegisterPredict(CLI::App& root) {
  auto* cmd = root.add_subcommand("predict", "predict a grasp rectangle on one image (any size)");
  static std::string checkpoint, image, out;
  static bool json = false;
  cmd->add_option("--checkpoint", checkpoint, "checkpoint file or run folder")->required();
  cmd->add_option("--image", image, "RGB image (PNG, JPEG, ...)")->required();
  cmd->add_option("--out", out, "write the image with the rectangle drawn (red) here");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    const cv::Mat img = ReadImage(image);
    GraspPredictor p = GraspPredictor::FromCheckpoint(checkpoint);
    GraspRect r;
    double ms = 0;
    try {
      p.Predict(img);  // warm-up: the first call allocates
      const auto t0 = std::chrono::steady_clock::now();
      r = p.Predict(img);
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    } catch (const Error& e) {
      throw Error(image + ": " + e.what());  // name the input too
    }
    const Corners c = ToCorners(r);
    if (!out.empty()) {
      cv::Mat o = img.clone();
      DrawGrasp(o, c, kPredColor, 2);
      WriteImage(out, o);
    }
    const double deg = r.theta * 180.0 / M_PI;
    if (json) return PrintJson({{"rect", GraspRectJson(r)}, {"ms", ms}});
    std::printf("grasp at (%.1f, %.1f), opening %.1f px, plate %.1f px, %.1f deg  [%.2f ms]\n", r.x,
                r.y, r.w, r.h, deg, ms);
  });
}

}  // namespace graspvs::app
