#include "graspvs/viz/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace graspvs {

namespace {
std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

cv::Mat PlotSeries(const std::vector<Series>& series, const PlotOptions& o) {
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar::all(255));
  const int left = 80, right = 20, top = 48, bottom = 50;
  const cv::Rect area(left, top, o.width - left - right, o.height - top - bottom);
  auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  auto ok = [&](double x, double y) { return std::isfinite(x) && std::isfinite(y) && (!o.log_y || y > 0); };

  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (ok(s.x[i], s.y[i])) {
        x0 = std::min(x0, s.x[i]);
        x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, ty(s.y[i]));
        y1 = std::max(y1, ty(s.y[i]));
      }
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, o.title, {left, 18}, font, 0.55, cv::Scalar::all(0), 1, cv::LINE_AA);
  cv::rectangle(img, area, cv::Scalar::all(0), 1);
  if (!(x1 >= x0) || !(y1 >= y0)) return img;  // nothing to draw
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x, double y) {
    return cv::Point2d(area.x + (x - x0) / (x1 - x0) * area.width,
                       area.y + area.height - (ty(y) - y0) / (y1 - y0) * area.height);
  };
  // Ticks and grid.
  for (int k = 0; k <= 5; ++k) {
    const double fx = x0 + (x1 - x0) * k / 5, fy = y0 + (y1 - y0) * k / 5;
    const int gx = area.x + area.width * k / 5, gy = area.y + area.height - area.height * k / 5;
    cv::line(img, {gx, area.y}, {gx, area.y + area.height}, cv::Scalar::all(230), 1);
    cv::line(img, {area.x, gy}, {area.x + area.width, gy}, cv::Scalar::all(230), 1);
    cv::putText(img, Fmt(fx), {gx - 15, area.y + area.height + 18}, font, 0.4, cv::Scalar::all(0), 1, cv::LINE_AA);
    cv::putText(img, Fmt(o.log_y ? std::pow(10, fy) : fy), {5, gy + 4}, font, 0.4, cv::Scalar::all(0), 1, cv::LINE_AA);
  }
  cv::putText(img, o.x_label, {area.x + area.width / 2 - 20, o.height - 10}, font, 0.5, cv::Scalar::all(0), 1, cv::LINE_AA);
  cv::putText(img, o.y_label + (o.log_y ? " (log)" : ""), {5, top - 12}, font, 0.4, cv::Scalar::all(0), 1, cv::LINE_AA);
  // Series and legend.
  int ly = area.y + 20;
  for (const auto& s : series) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (ok(s.x[i], s.y[i])) pts.push_back(px(s.x[i], s.y[i]));
    if (s.line && pts.size() > 1) cv::polylines(img, pts, false, s.color, 2, cv::LINE_AA);
    if (s.markers || !s.line || pts.size() == 1)
      for (const auto& p : pts) cv::circle(img, p, s.line ? 4 : 2, s.color, cv::FILLED, cv::LINE_AA);
    cv::line(img, {area.x + area.width - 170, ly - 4}, {area.x + area.width - 145, ly - 4}, s.color, 2);
    cv::putText(img, s.name, {area.x + area.width - 140, ly}, font, 0.45, cv::Scalar::all(0), 1, cv::LINE_AA);
    ly += 20;
  }
  return img;
}

}  // namespace graspvs
