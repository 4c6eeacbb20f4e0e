// Video and camera streams for a model loaded once: frames from a file or a camera, one call per
// frame, an optional overlay video, and the rate reached end to end. No LibTorch: the model is
// the caller's (predict --video, servo-stream).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace graspvs {

struct StreamOptions {
  std::string video;       // a video file (FFmpeg) or a numbered image (frames/0001.png:
                           // the sequence from it, until a number is missing), or
  int camera = -1;         // a camera index (/dev/videoN); exactly one of the two
  std::string out;         // overlay video to write: .avi (MJPG) or .mp4 (mp4v); empty: none
  int64_t max_frames = 0;  // stop after this many frames; 0: at the stream's end
  void Validate() const;   // OptionError naming the flag
  std::string Source() const;  // "FILE" or "camera N", for messages
};

struct StreamReport {
  int64_t frames = 0;
  double seconds = 0;     // wall time from before the first read to after the last write
  double fps = 0;         // frames / seconds: decoding, the model, drawing and writing included
  double source_fps = 0;  // the rate the file or camera declares (0 when it declares none)
  double median_call_ms = 0;  // the per-frame call's median wall time (the model and drawing)
};

// The per-frame call: the frame's index, the frame (8-bit BGR) and, when an overlay video is
// written, a copy of the frame to draw on (else nullptr).
using FrameFn = std::function<void(int64_t index, const cv::Mat& bgr, cv::Mat* overlay)>;

// Reads every frame (until max_frames, or `stop` turns true: a signal handler's flag) and calls
// on_frame. Throws Error naming the source when it cannot be opened or gives no frame, and
// naming `out` when the overlay cannot be written; the overlay is written under a temporary name
// and renamed into place when the stream ends, so a failed run leaves no half video.
StreamReport RunStream(const StreamOptions& o, const FrameFn& on_frame, const std::atomic<bool>* stop = nullptr);

}  // namespace graspvs
