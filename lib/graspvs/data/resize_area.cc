#include "graspvs/data/resize_area.h"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <immintrin.h>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace graspvs {

namespace {

// One source pixel's share of a destination pixel (OpenCV's DecimateAlpha).
struct Share {
  int d, s;
  float alpha;
};

// OpenCV's computeResizeAreaTab, in its double arithmetic: for each destination index, the
// source indices its footprint covers and their weights, in increasing source order.
std::vector<Share> AreaTable(int ssize, int dsize, double scale) {
  std::vector<Share> tab;
  for (int dx = 0; dx < dsize; ++dx) {
    const double fsx1 = dx * scale, fsx2 = fsx1 + scale;
    const double cell = std::min(scale, ssize - fsx1);
    int sx1 = static_cast<int>(std::ceil(fsx1)), sx2 = static_cast<int>(std::floor(fsx2));
    sx2 = std::min(sx2, ssize - 1);
    sx1 = std::min(sx1, sx2);
    if (sx1 - fsx1 > 1e-3) tab.push_back({dx, sx1 - 1, static_cast<float>((sx1 - fsx1) / cell)});
    for (int sx = sx1; sx < sx2; ++sx) tab.push_back({dx, sx, static_cast<float>(1.0 / cell)});
    if (fsx2 - sx2 > 1e-3) tab.push_back({dx, sx2, static_cast<float>(std::min(std::min(fsx2 - sx2, 1.), cell) / cell)});
  }
  return tab;
}

// OpenCV's saturate_cast<uchar>(float) on n values: its cvRound (cvtss2si: round half to even),
// then a clamp to 0..255; four at a time (cvtps2dq rounds the same way, the packs clamp).
void Saturate(const float* v, uchar* out, size_t n) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m128i r = _mm_cvtps_epi32(_mm_loadu_ps(v + i));
    const int packed = _mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(r, r), _mm_setzero_si128()));
    std::memcpy(out + i, &packed, 4);
  }
  for (; i < n; ++i) {
    const int r = _mm_cvtss_si32(_mm_set_ss(v[i]));
    out[i] = static_cast<uchar>(r < 0 ? 0 : r > 255 ? 255 : r);
  }
}

template <int CN>
void Resize(const cv::Mat& src, cv::Mat& dst, const std::vector<Share>& xtab, const std::vector<Share>& ytab) {
  const int dw = dst.cols;
  // Each destination column's run of entries in xtab (they are consecutive, column by column).
  std::vector<int> first(dw + 1, static_cast<int>(xtab.size()));
  for (int k = static_cast<int>(xtab.size()) - 1; k >= 0; --k) first[xtab[k].d] = k;
  std::vector<float> buf(static_cast<size_t>(dw) * CN), sum(buf.size());
  int buf_row = -1, dy = -1;
  auto flush = [&] { Saturate(sum.data(), dst.ptr<uchar>(dy), sum.size()); };
  for (const Share& y : ytab) {
    if (y.s != buf_row) {  // the horizontal pass of source row y.s (rows at a seam are used twice)
      const uchar* S = src.ptr<uchar>(y.s);
      for (int dx = 0; dx < dw; ++dx) {
        float t[CN] = {};
        for (int k = first[dx]; k < first[dx + 1]; ++k) {
          const uchar* p = S + xtab[k].s * CN;
          for (int c = 0; c < CN; ++c) t[c] = t[c] + p[c] * xtab[k].alpha;
        }
        for (int c = 0; c < CN; ++c) buf[dx * CN + c] = t[c];
      }
      buf_row = y.s;
    }
    const float beta = y.alpha;
    if (y.d != dy) {
      if (dy >= 0) flush();
      dy = y.d;
      for (size_t i = 0; i < sum.size(); ++i) sum[i] = 0.f + beta * buf[i];
    } else {
      for (size_t i = 0; i < sum.size(); ++i) sum[i] = sum[i] + beta * buf[i];
    }
  }
  if (dy >= 0) flush();
}

}  // namespace

void ResizeArea(const cv::Mat& src, cv::Mat& dst, cv::Size size) {
  // cv::resize's own choice of path: its scales, and the integer-factor test it makes.
  const double scale_x = 1. / (static_cast<double>(size.width) / src.cols);
  const double scale_y = 1. / (static_cast<double>(size.height) / src.rows);
  const bool integer = std::abs(scale_x - static_cast<int>(std::lround(scale_x))) < DBL_EPSILON &&
                       std::abs(scale_y - static_cast<int>(std::lround(scale_y))) < DBL_EPSILON;
  const int cn = src.channels();
  if (src.depth() != CV_8U || cn > 4 || size.empty() || size == src.size() || scale_x < 1 || scale_y < 1 || integer) {
    cv::resize(src, dst, size, 0, 0, cv::INTER_AREA);
    return;
  }
  const std::vector<Share> xtab = AreaTable(src.cols, size.width, scale_x);
  const std::vector<Share> ytab = AreaTable(src.rows, size.height, scale_y);
  cv::Mat out(size, src.type());  // not into dst directly: dst may be src
  switch (cn) {
    case 1: Resize<1>(src, out, xtab, ytab); break;
    case 2: Resize<2>(src, out, xtab, ytab); break;
    case 3: Resize<3>(src, out, xtab, ytab); break;
    default: Resize<4>(src, out, xtab, ytab); break;
  }
  dst = out;
}

}  // namespace graspvs
