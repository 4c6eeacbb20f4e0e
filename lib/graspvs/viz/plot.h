// Line plots drawn with OpenCV (no plotting library in Debian's C++ stack): loss curves now,
// servo trajectories later.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace graspvs {

struct Series {
  std::string name;
  std::vector<double> x, y;
  cv::Scalar color{200, 80, 0};
  bool markers = false;  // draw a dot at each point (for sparse series)
  bool line = true;      // join the points (false: a scatter)
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_y = false;
  int width = 900, height = 500;
};

// Axes with ticks, the series, a legend. Non-finite points (and y <= 0 on a log axis) are skipped.
cv::Mat PlotSeries(const std::vector<Series>& series, const PlotOptions& options);

}  // namespace graspvs
