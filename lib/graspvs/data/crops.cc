#include "graspvs/data/crops.h"

#include <algorithm>
#include <cmath>

#include "graspvs/common/error.h"
#include "graspvs/data/resize_area.h"
#include "graspvs/common/rng.h"

namespace graspvs {

std::string CropOptions::Validate() const {
  if (window <= 0) return "crop.window must be > 0";
  if (out_size <= 0) return "crop.out_size must be > 0";
  if (!(stride >= 1)) return "crop.stride must be >= 1 px";
  return "";
}

OffsetRange FeasibleOffsets(const CornellImage& image, const CropOptions& o) {
  double min_x = INFINITY, max_x = -INFINITY, min_y = INFINITY, max_y = -INFINITY;
  for (const auto& c : image.positives)
    for (const auto& p : c) {
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
    }
  OffsetRange r;
  // Window [ox, ox + window] must contain [min_x, max_x] and lie inside the image.
  r.x_lo = std::max(0, static_cast<int>(std::ceil(max_x - o.window)));
  r.x_hi = std::min(image.width - o.window, static_cast<int>(std::floor(min_x)));
  r.y_lo = std::max(0, static_cast<int>(std::ceil(max_y - o.window)));
  r.y_hi = std::min(image.height - o.window, static_cast<int>(std::floor(min_y)));
  return r;
}

namespace {
void CheckOptions(const CornellDataset& ds, const CropOptions& o) {
  if (const std::string why = o.Validate(); !why.empty()) throw OptionError(why);
  for (const auto& im : ds.images)
    if (im.width < o.window || im.height < o.window)
      throw DataError(im.image_path + ": " + std::to_string(im.width) + "x" +
                      std::to_string(im.height) + " is smaller than the " +
                      std::to_string(o.window) + " px crop window (or was not decoded)");
}

int Steps(int lo, int hi, double stride) {
  return lo > hi ? 0 : static_cast<int>(std::floor((hi - lo) / stride)) + 1;
}
// The k-th offset of the grid; k * stride <= hi - lo keeps it <= hi after rounding.
int Offset(int lo, int k, double stride) { return lo + static_cast<int>(std::lround(k * stride)); }
}  // namespace

std::vector<int> CountCrops(const CornellDataset& ds, const std::vector<int>& image_indices,
                            const CropOptions& o) {
  CheckOptions(ds, o);
  std::vector<int> counts;
  for (int i : image_indices) {
    const OffsetRange r = FeasibleOffsets(ds.images.at(i), o);
    counts.push_back(Steps(r.x_lo, r.x_hi, o.stride) * Steps(r.y_lo, r.y_hi, o.stride));
  }
  return counts;
}

std::vector<CropInstance> BuildCropIndex(const CornellDataset& ds,
                                         const std::vector<int>& image_indices,
                                         const CropOptions& o) {
  CheckOptions(ds, o);
  std::vector<CropInstance> index;
  for (int i : image_indices) {
    const CornellImage& im = ds.images.at(i);
    const OffsetRange r = FeasibleOffsets(im, o);
    const uint64_t n = im.positives.size();
    const int nx = Steps(r.x_lo, r.x_hi, o.stride), ny = Steps(r.y_lo, r.y_hi, o.stride);
    for (int ky = 0; ky < ny; ++ky)
      for (int kx = 0; kx < nx; ++kx) {
        const int ox = Offset(r.x_lo, kx, o.stride), oy = Offset(r.y_lo, ky, o.stride);
        // One independent stream per (seed, image, offset): reproducible for any subset.
        Rng rng(o.seed ^ (static_cast<uint64_t>(im.id) << 40) ^
                (static_cast<uint64_t>(ox) << 20) ^ static_cast<uint64_t>(oy));
        index.push_back({i, ox, oy, static_cast<int>(rng.Uniform(n))});
      }
  }
  return index;
}

cv::Mat MakeCrop(const cv::Mat& image, const CropInstance& in, const CropOptions& o) {
  if (in.ox < 0 || in.oy < 0 || in.ox + o.window > image.cols || in.oy + o.window > image.rows)
    throw Error("crop window outside the image");
  cv::Mat out;
  ResizeArea(image(cv::Rect(in.ox, in.oy, o.window, o.window)), out, cv::Size(o.out_size, o.out_size));
  return out;
}

std::vector<Corners> CropLabels(const CornellImage& image, const CropInstance& in,
                                const CropOptions& o) {
  std::vector<Corners> out;
  out.reserve(image.positives.size());
  for (const auto& c : image.positives) out.push_back(ToWindow(c, in.ox, in.oy, o.Scale()));
  return out;
}

int CentralPositive(const CornellImage& image) {
  if (image.positives.empty()) return -1;
  double mx = 0, my = 0;
  std::vector<GraspRect> r;
  for (const Corners& c : image.positives) {
    r.push_back(FromCorners(c));
    mx += r.back().x / image.positives.size();
    my += r.back().y / image.positives.size();
  }
  int best = 0;
  for (size_t k = 1; k < r.size(); ++k)
    if (std::hypot(r[k].x - mx, r[k].y - my) < std::hypot(r[best].x - mx, r[best].y - my)) best = static_cast<int>(k);
  return best;
}

}  // namespace graspvs
