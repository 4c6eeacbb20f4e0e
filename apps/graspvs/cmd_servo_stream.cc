#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "graspvs/common/error.h"
#include "graspvs/data/image_io.h"
#include "graspvs/serve/vs_predictor.h"
#include "stream_flags.h"

namespace graspvs::app {

void RegisterServoStream(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "servo-stream", "the VS model's camera velocity for every frame of a video or camera, against a desired image");
  static std::string vs_checkpoint, desired_path, out;
  static StreamOptions stream;
  static bool json = false;
  cmd->add_option("--vs-checkpoint", vs_checkpoint, "VS checkpoint or run folder")->required();
  cmd->add_option("--desired", desired_path, "the desired (reference) view, an image")->required();
  AddStreamFlags(cmd, stream);
  cmd->add_option("--out", out, "write an .avi/.mp4 video with the velocity drawn on each frame here");
  cmd->add_flag("--json", json, "accepted for the CLI contract: the stream prints one JSON line per frame");
  cmd->callback([] {
    stream.out = out;
    stream.Validate();
    const cv::Mat desired = ReadImage(desired_path);
    VsPredictor p = VsPredictor::FromCheckpoint(vs_checkpoint);
    StopStreamsOnSignals();
    const StreamReport r = RunStream(stream, [&](int64_t i, const cv::Mat& frame, cv::Mat* overlay) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::array<double, 6> v = p.Predict(desired, frame);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      for (double x : v)
        if (!std::isfinite(x)) throw Error(stream.Source() + ": frame " + std::to_string(i) + ": the model's velocity is not finite");
      if (overlay) {
        char line[160];
        std::snprintf(line, sizeof line, "v %+.3f %+.3f %+.3f m/s  w %+.3f %+.3f %+.3f rad/s", v[0], v[1], v[2], v[3], v[4], v[5]);
        cv::putText(*overlay, line, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 3, cv::LINE_AA);
        cv::putText(*overlay, line, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1, cv::LINE_AA);
      }
      std::printf("%s\n", nlohmann::json({{"frame", i}, {"v", v}, {"units", "m/s, rad/s (current camera frame, lambda 1)"}, {"ms", ms}})
                              .dump()
                              .c_str());
      std::fflush(stdout);
    }, &StreamStop());
    PrintStreamSummary("servo-stream", stream, r);
  });
}

}  // namespace graspvs::app
