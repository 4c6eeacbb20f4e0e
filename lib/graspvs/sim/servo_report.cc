#include "graspvs/sim/servo_report.h"

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/viz/plot.h"

namespace fs = std::filesystem;

namespace graspvs {

namespace {
const char* kAxes[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
const cv::Scalar kColours[3] = {cv::Scalar(40, 40, 220), cv::Scalar(40, 160, 40), cv::Scalar(220, 100, 30)};
}  // namespace

nlohmann::json ServoSummary(const ServoResult& r) {
  const std::array<double, 6>& e = r.final_error;
  const double per_iteration_ms = r.iterations > 0 ? 1000 * r.wall_seconds / r.iterations : 0;
  return {{"converged", r.converged},
          {"stop_reason", r.stop_reason},
          {"iterations", r.iterations},
          {"sim_seconds", r.sim_seconds},
          {"wall_seconds", r.wall_seconds},
          {"loop_hz", per_iteration_ms > 0 ? 1000 / per_iteration_ms : 0},
          {"ms_per_iteration",
           {{"render", r.render_ms / std::max(1, r.iterations)},
            {"controller", r.controller_ms / std::max(1, r.iterations)},
            {"monitor", r.monitor_ms / std::max(1, r.iterations)}}},
          {"final_error",
           {{"x_mm", e[0]}, {"y_mm", e[1]}, {"z_mm", e[2]}, {"alpha_deg", e[3]}, {"beta_deg", e[4]}, {"gamma_deg", e[5]}}},
          {"final_image_error_px", r.final_image_px},
          {"final_pose", r.final_pose}};
}

void WriteServoReport(const ServoResult& r, const Pose6& desired, const std::string& out_dir) {
  fs::create_directories(out_dir);
  {
    std::ofstream csv(out_dir + "/trajectory.csv");
    csv << "t,x,y,z,alpha,beta,gamma,vx,vy,vz,wx,wy,wz,ux,uy,uz,uwx,uwy,uwz,l1,visible,image_px\n";
    for (const ServoStep& s : r.steps) {
      csv << s.t;
      for (double p : s.pose) csv << ',' << p;
      for (int a = 0; a < 6; ++a) csv << ',' << s.v[a];
      for (int a = 0; a < 6; ++a) csv << ',' << s.u[a];
      csv << ',' << s.l1 << ',' << s.visible << ',' << s.image_px << '\n';
    }
    if (!csv) throw Error(out_dir + "/trajectory.csv: cannot write");
  }
  std::vector<double> t;
  for (const ServoStep& s : r.steps) t.push_back(s.t);
  auto pose_plot = [&](int first, const std::string& title, const std::string& unit, double k) {
    std::vector<Series> series;
    for (int a = first; a < first + 3; ++a) {
      Series s{kAxes[a], t, {}, kColours[a - first]};
      Series set{std::string(kAxes[a]) + " desired", {t.front(), t.back()}, {k * desired[a], k * desired[a]},
                 kColours[a - first] * 0.5 + cv::Scalar::all(127)};
      for (const ServoStep& st : r.steps) s.y.push_back(k * (a < 3 ? st.pose[a] : desired[a] + st.error[a]));
      series.push_back(s);
      series.push_back(set);
    }
    PlotOptions o;
    o.title = title;
    o.x_label = "time (s)";
    o.y_label = unit;
    return PlotSeries(series, o);
  };
  cv::imwrite(out_dir + "/position.png", pose_plot(0, "camera position and setpoint", "mm", 1000));
  cv::imwrite(out_dir + "/orientation.png", pose_plot(3, "camera orientation and setpoint", "deg", 1));
  {
    std::vector<Series> series;
    const char* names[6] = {"vx (cm/s)", "vy", "vz", "wx (deg/s)", "wy", "wz"};
    for (int a = 0; a < 6; ++a) {
      Series s{names[a], t, {}, kColours[a % 3] * (a < 3 ? 1.0 : 0.6)};
      for (const ServoStep& st : r.steps) s.y.push_back(st.u[a] * (a < 3 ? 100 : 180 / M_PI));
      series.push_back(s);
    }
    PlotOptions o;
    o.title = "control signal (lambda * v, saturated)";
    o.x_label = "time (s)";
    o.y_label = "cm/s, deg/s";
    cv::imwrite(out_dir + "/control.png", PlotSeries(series, o));
  }
  {
    // The 3D trajectory as two projections side by side: top view (x, y) and side view (x, z).
    std::vector<cv::Mat> views;
    for (int b : {1, 2}) {
      Series path{"camera path", {}, {}, kColours[0]};
      for (const ServoStep& st : r.steps) path.x.push_back(1000 * st.pose[0]), path.y.push_back(1000 * st.pose[b]);
      Series from{"start", {path.x.front()}, {path.y.front()}, cv::Scalar(0, 140, 255), true};
      Series to{"desired", {1000 * desired[0]}, {1000 * desired[b]}, kColours[1], true};
      PlotOptions o;
      o.title = b == 1 ? "trajectory, top view" : "trajectory, side view";
      o.x_label = "x (mm)";
      o.y_label = b == 1 ? "y (mm)" : "z (mm)";
      o.width = 600;
      views.push_back(PlotSeries({path, from, to}, o));
    }
    cv::Mat both;
    cv::hconcat(views, both);
    cv::imwrite(out_dir + "/trajectory_3d.png", both);
  }
  if (!r.strip.empty()) {
    std::vector<cv::Mat> small;
    for (const cv::Mat& d : r.strip) {
      cv::Mat s;
      cv::resize(d, s, cv::Size(d.cols / 3, d.rows / 3), 0, 0, cv::INTER_AREA);
      small.push_back(s);
    }
    cv::Mat strip;
    cv::hconcat(small, strip);
    cv::imwrite(out_dir + "/strip.png", strip);
  }
  cv::imwrite(out_dir + "/desired.png", r.desired_image);
  cv::imwrite(out_dir + "/final.png", r.final_image);
  std::ofstream(out_dir + "/servo.json") << ServoSummary(r).dump(1) << "\n";
}

}  // namespace graspvs
