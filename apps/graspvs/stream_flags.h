// The flags of a stream mode (predict --video, servo-stream) and the stop signal: SIGINT or
// SIGTERM ends a camera stream cleanly (the overlay video is finished, the summary printed).
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "graspvs/serve/stream.h"

namespace graspvs::app {

inline void AddStreamFlags(CLI::App* cmd, StreamOptions& o) {
  cmd->add_option("--video", o.video, "a video file: one JSON line per frame");
  cmd->add_option("--camera", o.camera, "a camera index (/dev/videoN): one JSON line per frame");
  cmd->add_option("--max-frames", o.max_frames, "stop after this many frames (0: the stream's end)");
}

// The flag a signal turns true; RunStream polls it between frames.
inline std::atomic<bool>& StreamStop() {
  static std::atomic<bool> stop{false};
  return stop;
}
inline void StopStreamsOnSignals() {
  auto handler = [](int) { StreamStop().store(true); };
  std::signal(SIGINT, handler);
  std::signal(SIGTERM, handler);
}

// The stream's last stdout line, {"summary": {...}}, and one line for people on stderr.
inline void PrintStreamSummary(const char* command, const StreamOptions& o, const StreamReport& r) {
  const nlohmann::json summary = {{"frames", r.frames}, {"seconds", r.seconds}, {"fps", r.fps},
                                  {"source_fps", r.source_fps}, {"median_frame_ms", r.median_call_ms}};
  std::printf("%s\n", nlohmann::json({{"summary", summary}}).dump().c_str());
  std::string extra;
  if (r.source_fps > 0) extra += ", source " + std::to_string(static_cast<int>(r.source_fps + 0.5)) + " fps";
  if (!o.out.empty()) extra += "; overlay " + o.out;
  std::fprintf(stderr, "graspvs %s: %ld frames of %s in %.2f s: %.1f frames/s end to end (per frame median %.2f ms)%s\n",
               command, static_cast<long>(r.frames), o.Source().c_str(), r.seconds, r.fps, r.median_call_ms, extra.c_str());
}

}  // namespace graspvs::app
