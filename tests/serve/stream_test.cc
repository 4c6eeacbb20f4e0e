#include "graspvs/serve/stream.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "graspvs/common/error.h"
#include "test_util.h"

namespace graspvs {
namespace {

using test::TempDir;

// A video OpenCV writes: frame k is a flat grey of level 20 k (MJPG keeps flat frames to +-2).
void WriteGreyVideo(const std::string& path, int frames, cv::Size size = {96, 64}) {
  cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, size);
  ASSERT_TRUE(w.isOpened()) << path;
  for (int k = 0; k < frames; ++k) w.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(20 * k)));
}

std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> n;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

std::string ErrorOf(const StreamOptions& o) {
  try {
    RunStream(o, [](int64_t, const cv::Mat&, cv::Mat*) {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Stream, EveryFrameInOrderAndTheOverlayVideo) {
  TempDir t;
  WriteGreyVideo(t / "in.avi", 6);
  StreamOptions o;
  o.video = t / "in.avi";
  o.out = t / "overlay.avi";
  std::vector<int64_t> seen;
  std::vector<double> levels;
  const StreamReport r = RunStream(o, [&](int64_t i, const cv::Mat& f, cv::Mat* overlay) {
    seen.push_back(i);
    levels.push_back(cv::mean(f)[0]);
    ASSERT_NE(overlay, nullptr);
    EXPECT_EQ(overlay->size(), f.size());
    cv::rectangle(*overlay, {10, 10}, {40, 40}, {0, 0, 255}, cv::FILLED);  // drawn on the copy only
    EXPECT_NEAR(cv::mean(f)[2], 20.0 * i, 3);
  });
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(seen, (std::vector<int64_t>{0, 1, 2, 3, 4, 5}));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(levels[k], 20.0 * k, 3) << k;
  EXPECT_NEAR(r.source_fps, 25.0, 1e-6);
  EXPECT_GT(r.fps, 0);
  EXPECT_GE(r.median_call_ms, 0);
  // The overlay video holds the six frames with the drawing, and no temporary is left.
  cv::VideoCapture back(t / "overlay.avi");
  ASSERT_TRUE(back.isOpened());
  cv::Mat f;
  int n = 0;
  while (back.read(f)) {
    const cv::Vec3b inside = f.at<cv::Vec3b>(25, 25), outside = f.at<cv::Vec3b>(55, 70);
    EXPECT_GT(inside[2], 200) << n;
    EXPECT_LT(inside[0], 60) << n;
    EXPECT_NEAR(outside[0], 20.0 * n, 4) << n;
    ++n;
  }
  EXPECT_EQ(n, 6);
  EXPECT_EQ(Names(t.path()), (std::vector<std::string>{"in.avi", "overlay.avi"}));
}

TEST(Stream, ANumberedImageStartsAnImageSequence) {
  TempDir t;
  for (int k = 7; k <= 9; ++k) cv::imwrite(t / ("f00" + std::to_string(k) + ".png"), cv::Mat(40, 50, CV_8UC3, cv::Scalar::all(20 * k)));
  StreamOptions o;
  o.video = t / "f008.png";  // from 8 on: 8 and 9
  std::vector<double> levels;
  const StreamReport r = RunStream(o, [&](int64_t, const cv::Mat& f, cv::Mat*) { levels.push_back(cv::mean(f)[0]); });
  EXPECT_EQ(r.frames, 2);
  EXPECT_EQ(r.source_fps, 0);  // a sequence has no rate of its own
  EXPECT_EQ(levels, (std::vector<double>{160, 180}));  // PNG: exact
}

TEST(Stream, MaxFramesAndTheStopFlag) {
  TempDir t;
  WriteGreyVideo(t / "in.avi", 8);
  StreamOptions o;
  o.video = t / "in.avi";
  o.max_frames = 3;
  EXPECT_EQ(RunStream(o, [](int64_t, const cv::Mat&, cv::Mat* overlay) { EXPECT_EQ(overlay, nullptr); }).frames, 3);
  o.max_frames = 0;
  std::atomic<bool> stop{false};
  const StreamReport r = RunStream(o, [&](int64_t i, const cv::Mat&, cv::Mat*) { stop = i == 4; }, &stop);
  EXPECT_EQ(r.frames, 5);  // the flag is read between frames
}

TEST(Stream, BadInputIsOneErrorAndLeavesNothing) {
  TempDir t;
  WriteGreyVideo(t / "in.avi", 2);
  t.Write("notes.txt", "not a video");
  StreamOptions o;
  EXPECT_EQ(ErrorOf(o), "give one of --video FILE and --camera N");
  o.video = t / "in.avi";
  o.camera = 0;
  EXPECT_EQ(ErrorOf(o), "give one of --video FILE and --camera N");
  o.camera = -1;
  o.video = t / "missing.avi";
  EXPECT_EQ(ErrorOf(o), "--video " + (t / "missing.avi") + ": no such file");
  o.video = t / "in.avi";
  o.out = t / "o.gif";
  EXPECT_EQ(ErrorOf(o), "--out " + (t / "o.gif") + ": an overlay video is .avi (MJPG) or .mp4 (mp4v)");
  o.out = t / "no/o.avi";
  EXPECT_EQ(ErrorOf(o), "--out " + (t / "no/o.avi") + ": folder " + (t / "no") + " does not exist");
  o.max_frames = -1;
  o.out = "";
  EXPECT_EQ(ErrorOf(o), "--max-frames must be >= 0");
  // A file that is not a video, and a per-frame call that fails: an error, and no overlay file.
  o.max_frames = 0;
  o.video = t / "notes.txt";
  o.out = t / "o.avi";
  EXPECT_NE(ErrorOf(o).find(t / "notes.txt"), std::string::npos) << ErrorOf(o);
  o.video = t / "in.avi";
  EXPECT_THROW(RunStream(o, [](int64_t i, const cv::Mat&, cv::Mat*) { if (i == 1) throw Error("model failed"); }), Error);
  EXPECT_EQ(Names(t.path()), (std::vector<std::string>{"in.avi", "notes.txt"}));
}

}  // namespace
}  // namespace graspvs
