#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"
#include "graspvs/serve/grasp_predictor.h"
#include "graspvs/viz/overlay.h"
#include "stream_flags.h"

namespace graspvs::app {

namespace {
double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void RegisterPredict(CLI::App& root) {
  auto* cmd = root.add_subcommand("predict", "predict a grasp rectangle on one image (any size), or on every frame of a video or camera");
  static std::string checkpoint, image, out;
  static bool json = false;
  static StreamOptions stream;
  cmd->add_option("--checkpoint", checkpoint, "checkpoint file or run folder")->required();
  cmd->add_option("--image", image, "RGB image (PNG, JPEG, ...)");
  AddStreamFlags(cmd, stream);
  cmd->add_option("--out", out, "write the image (or, for a stream, an .avi/.mp4 video) with the rectangle drawn (red) here");
  cmd->add_flag("--json", json, "print one JSON object (a stream prints one JSON line per frame either way)");
  cmd->callback([] {
    const bool streaming = !stream.video.empty() || stream.camera >= 0;
    if (streaming == !image.empty()) throw OptionError("give one of --image IMG, --video FILE and --camera N");
    if (streaming) {
      stream.out = out;
      stream.Validate();  // before the model loads
      GraspPredictor p = GraspPredictor::FromCheckpoint(checkpoint);
      StopStreamsOnSignals();
      const StreamReport r = RunStream(stream, [&](int64_t i, const cv::Mat& frame, cv::Mat* overlay) {
        const auto t0 = std::chrono::steady_clock::now();
        GraspRect g;
        try {
          g = p.Predict(frame);
        } catch (const Error& e) {
          throw Error(stream.Source() + ": frame " + std::to_string(i) + ": " + e.what());
        }
        const double ms = MsSince(t0);
        if (overlay) DrawGrasp(*overlay, ToCorners(g), kPredColor, 2);
        std::printf("%s\n", nlohmann::json({{"frame", i}, {"rect", GraspRectJson(g)}, {"ms", ms}}).dump().c_str());
        std::fflush(stdout);  // a line per frame, as it happens (a reader may be a pipe)
      }, &StreamStop());
      PrintStreamSummary("predict", stream, r);
      return;
    }
    const cv::Mat img = ReadImage(image);
    GraspPredictor p = GraspPredictor::FromCheckpoint(checkpoint);
    GraspRect r;
    double ms = 0;
    try {
      p.Predict(img);  // warm-up: the first call allocates
      const auto t0 = std::chrono::steady_clock::now();
      r = p.Predict(img);
      ms = MsSince(t0);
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
