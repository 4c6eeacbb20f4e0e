#include "graspvs/viz/overlay.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/files.h"
#include "graspvs/data/image_io.h"
#include "graspvs/common/rng.h"

namespace graspvs {

void DrawGrasp(cv::Mat& image, const Corners& c, const cv::Scalar& color, int thickness) {
  constexpr int kShift = 4;  // 1/16 px
  auto pt = [](const Point2& p) {
    return cv::Point(cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift)));
  };
  for (int i = 0; i < 4; ++i) {
    const bool plate = (i % 2) == 1;  // edges 1->2 and 3->0
    cv::line(image, pt(c[i]), pt(c[(i + 1) % 4]), color, plate ? thickness + 1 : thickness,
             cv::LINE_AA, kShift);
  }
}

void Caption(cv::Mat& image, const std::string& text, double scale) {
  const cv::Point at{4, static_cast<int>(4 + 25 * scale)};
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar::all(0), 3, cv::LINE_AA);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar::all(255), 1, cv::LINE_AA);
}

cv::Mat Montage(const std::vector<cv::Mat>& tiles, int cols, int gap) {
  if (tiles.empty()) return {};
  const int w = tiles[0].cols, h = tiles[0].rows;
  const int n = static_cast<int>(tiles.size());
  cols = std::max(1, std::min(cols, n));
  const int rows = (n + cols - 1) / cols;
  cv::Mat out(gap + rows * (h + gap), gap + cols * (w + gap), CV_8UC3, cv::Scalar::all(255));
  for (int i = 0; i < n; ++i)
    tiles[i].copyTo(out(cv::Rect(gap + (i % cols) * (w + gap), gap + (i / cols) * (h + gap), w, h)));
  return out;
}

cv::Mat CropPreview(const CornellDataset& ds, const std::vector<CropInstance>& index,
                    const CropOptions& options, int count, uint64_t seed,
                    const AugmentOptions& augment) {
  std::vector<size_t> pick(index.size());
  for (size_t i = 0; i < pick.size(); ++i) pick[i] = i;
  Rng rng(seed);
  rng.Shuffle(pick);
  pick.resize(std::min<size_t>(pick.size(), static_cast<size_t>(std::max(count, 0))));
  std::sort(pick.begin(), pick.end());

  std::vector<cv::Mat> tiles;
  int loaded = -1;
  cv::Mat source;
  for (size_t k : pick) {
    const CropInstance& in = index[k];
    const CornellImage& im = ds.images.at(in.image);
    if (in.image != loaded) {
      source = ReadImage(im.image_path);
      loaded = in.image;
    }
    std::vector<Corners> labels;
    cv::Mat tile = AugmentedCrop(source, im, in, options, augment, Rng::Derive(seed, k), &labels);
    for (const auto& c : labels) DrawGrasp(tile, c, kLabelColor, 1);
    DrawGrasp(tile, labels[in.target], kTargetColor, 2);
    char caption[64];
    std::snprintf(caption, sizeof caption, "pcd%04d (%d,%d)", im.id, in.ox, in.oy);
    Caption(tile, caption);
    tiles.push_back(tile);
  }
  return Montage(tiles, 4);
}

void WriteImage(const std::string& path, const cv::Mat& image) {
  // The temporary name keeps the extension: it picks the format (a .jpg is JPEG).
  WriteAtomically(path, [&](const std::string& tmp) {
    bool ok = false;
    try {
      ok = !image.empty() && cv::imwrite(tmp, image);
    } catch (const cv::Exception& e) {
      throw Error("cannot write image " + path + ": " + e.err);
    }
    if (!ok) throw Error("cannot write image " + path);
  });
}

}  // namespace graspvs
