#include "graspvs/serve/stream.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {
// A numbered image (frames/0001.png) starts an image sequence: it and the files numbered after it.
bool IsImageSequence(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

// Decodes frames on its own thread, at most two ahead, so that decoding overlaps the model.
class FrameReader {
 public:
  FrameReader(cv::VideoCapture& cap, std::string source) : cap_(cap), source_(std::move(source)), thread_([this] { Loop(); }) {}
  ~FrameReader() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      quit_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  // The next frame; false at the stream's end. Rethrows the reader's error.
  bool Next(cv::Mat* frame) {
    std::unique_lock<std::mutex> lock(mu_);
    changed_.wait(lock, [&] { return !queue_.empty() || ended_; });
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    *frame = std::move(queue_.front());
    queue_.pop_front();
    changed_.notify_all();
    return true;
  }

 private:
  void Loop() {
    try {
      for (;;) {
        {
          std::unique_lock<std::mutex> lock(mu_);
          changed_.wait(lock, [&] { return queue_.size() < 2 || quit_; });
          if (quit_) break;
        }
        cv::Mat f;
        if (!cap_.read(f) || f.empty()) break;
        std::lock_guard<std::mutex> lock(mu_);
        queue_.push_back(std::move(f));
        changed_.notify_all();
      }
    } catch (const cv::Exception& e) {
      std::lock_guard<std::mutex> lock(mu_);
      error_ = std::make_exception_ptr(Error(source_ + ": cannot decode a frame: " + e.what()));
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu_);
    ended_ = true;
    changed_.notify_all();
  }

  cv::VideoCapture& cap_;
  const std::string source_;
  std::mutex mu_;
  std::condition_variable changed_;
  std::deque<cv::Mat> queue_;
  bool ended_ = false, quit_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts once the rest is built
};

// OpenCV warns on stderr when an image sequence ends (the next file is missing): not news here.
class QuietOpenCv {
 public:
  QuietOpenCv() : level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR)) {}
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(level_); }

 private:
  cv::utils::logging::LogLevel level_;
};
}  // namespace

void StreamOptions::Validate() const {
  if (video.empty() == (camera < 0)) throw OptionError("give one of --video FILE and --camera N");
  if (max_frames < 0) throw OptionError("--max-frames must be >= 0");
  if (!out.empty()) {
    const std::string ext = fs::path(out).extension().string();
    if (ext != ".avi" && ext != ".mp4") throw OptionError("--out " + out + ": an overlay video is .avi (MJPG) or .mp4 (mp4v)");
    const fs::path dir = fs::path(out).parent_path();
    if (!dir.empty() && !fs::is_directory(dir)) throw OptionError("--out " + out + ": folder " + dir.string() + " does not exist");
  }
  if (!video.empty() && !fs::is_regular_file(video)) throw OptionError("--video " + video + ": no such file");
}

std::string StreamOptions::Source() const { return video.empty() ? "camera " + std::to_string(camera) : video; }

StreamReport RunStream(const StreamOptions& o, const FrameFn& on_frame, const std::atomic<bool>* stop) {
  o.Validate();
  cv::VideoCapture cap;
  const bool sequence = IsImageSequence(o.video);
  bool opened = false;
  try {  // one backend named, so that OpenCV does not try (and log) every other one
    opened = !o.video.empty() ? cap.open(o.video, sequence ? cv::CAP_IMAGES : cv::CAP_FFMPEG)
                              : cap.open(o.camera);
  } catch (const cv::Exception&) {
  }
  if (!opened) throw Error(o.Source() + ": cannot open as a video (no decoder for it, or no such device)");
  const QuietOpenCv quiet;
  StreamReport r;
  // An image sequence says 1 fps; it has no rate.
  r.source_fps = sequence ? 0.0 : std::max(0.0, cap.get(cv::CAP_PROP_FPS));
  const int fourcc = fs::path(o.out).extension() == ".mp4" ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                                                            : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  std::vector<double> call_ms;
  const auto t0 = std::chrono::steady_clock::now();
  // tmp: where the overlay video goes (empty: none).
  auto run = [&](const std::string& tmp) {
    cv::VideoWriter writer;
    cv::Mat frame, overlay;
    FrameReader reader(cap, o.Source());
    while ((o.max_frames == 0 || r.frames < o.max_frames) && !(stop && stop->load())) {
      if (!reader.Next(&frame)) break;
      if (frame.type() != CV_8UC3) throw Error(o.Source() + ": frame " + std::to_string(r.frames) + " is not 8-bit colour");
      if (!tmp.empty()) frame.copyTo(overlay);
      const auto c0 = std::chrono::steady_clock::now();
      on_frame(r.frames, frame, tmp.empty() ? nullptr : &overlay);
      call_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count());
      if (!tmp.empty()) {
        if (overlay.size() != frame.size() || overlay.type() != CV_8UC3)
          throw Error("internal: the per-frame call changed the overlay's size or type");
        // Opened at the first frame, whose size is the stream's.
        if (!writer.isOpened() && !writer.open(tmp, fourcc, r.source_fps > 0 ? r.source_fps : 30.0, overlay.size()))
          throw Error(o.out + ": cannot write an overlay video (no encoder for it here)");
        writer.write(overlay);
      }
      ++r.frames;
    }
    if (r.frames == 0) throw Error(o.Source() + ": no frame could be read");
    writer.release();
  };
  if (o.out.empty()) {
    run("");
  } else {
    WriteAtomically(o.out, run);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.fps = r.seconds > 0 ? r.frames / r.seconds : 0;
  std::nth_element(call_ms.begin(), call_ms.begin() + call_ms.size() / 2, call_ms.end());
  r.median_call_ms = call_ms[call_ms.size() / 2];  // not empty: a stream without frames threw
  return r;
}

}  // namespace graspvs
