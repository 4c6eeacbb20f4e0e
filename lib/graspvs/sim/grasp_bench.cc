#include "graspvs/sim/grasp_bench.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspvs/common/error.h"
#include "graspvs/common/rng.h"
#include "graspvs/common/stats.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/geometry/camera.h"
#include "graspvs/config/vs_config.h"

namespace fs = std::filesystem;

namespace graspvs {

std::string GraspBenchOptions::Validate() const {
  if (root.empty()) return "grasp_bench.root must name a Cornell-format folder";
  if (targets < 1) return "grasp_bench.targets must be >= 1";
  if (attempts < 1) return "grasp_bench.attempts must be >= 1";
  for (double v : start_sd)
    if (!(v >= 0)) return "grasp_bench.start_sd must be >= 0";
  if (!(width_m > 0)) return "grasp_bench.width_m must be > 0";
  if (!(max_error_mm > 0) || !(max_error_deg > 0)) return "grasp_bench.max_error_mm and grasp_bench.max_error_deg must be > 0";
  return "";
}

GraspBenchOptions ReadGraspBenchOptions(const Config& c) {
  GraspBenchOptions o;
  o.root = c.Get<std::string>("grasp_bench.root");
  o.targets = c.Get<int>("grasp_bench.targets");
  o.attempts = c.Get<int>("grasp_bench.attempts");
  o.start_sd = ReadPoseKey(c, "grasp_bench.start_sd");
  o.width_m = c.Get<double>("grasp_bench.width_m");
  o.max_error_mm = c.Get<double>("grasp_bench.max_error_mm");
  o.max_error_deg = c.Get<double>("grasp_bench.max_error_deg");
  o.rule.max_angle_deg = c.Get<double>("eval.max_angle_deg");
  o.rule.min_jaccard = c.Get<double>("eval.min_jaccard");
  c.Check(o.Validate());
  return o;
}

Corners ImageRectToTable(const Corners& px, const CameraIntrinsics& k, const Pose6& pose, double depth) {
  Corners out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d pb = BackProject(k, pose, px[i].x, px[i].y, depth);
    out[i] = {pb.x(), pb.y()};
  }
  return out;
}

namespace {

// The labels' (x, y) in the base frame: on the object's top when it stands in relief.
Corners TextureToTable(const PlanarScene& s, const Corners& c) {
  Corners out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = s.TableAt(c[i].x, c[i].y);
    out[i] = {p.x(), p.y()};
  }
  return out;
}

void DrawRect(cv::Mat& img, const std::vector<cv::Point>& pts, const cv::Scalar& colour) {
  cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, colour, 2, cv::LINE_AA);
}

}  // namespace

nlohmann::json RunGraspBench(const SimConfig& sim, const GraspBenchOptions& o, const VsController& controller,
                             const GraspDetector& detector, const std::string& out_dir,
                             const std::function<void(int, int)>& progress) {
  const CornellDataset ds = LoadCornell(o.root);
  // One image per object (the first of each), as many objects as asked: distinct targets.
  std::vector<int> picks;
  std::map<int, bool> seen;
  for (int i = 0; i < static_cast<int>(ds.images.size()) && static_cast<int>(picks.size()) < o.targets; ++i) {
    const int object = ds.HasObjects() ? ds.images[i].object_id : i;
    if (!seen[object]) seen[object] = true, picks.push_back(i);
  }
  if (static_cast<int>(picks.size()) < o.targets)
    spdlog::warn("{}: only {} distinct targets (grasp_bench.targets {})", o.root, picks.size(), o.targets);
  fs::create_directories(out_dir);
  std::ofstream csv(out_dir + "/attempts.csv");
  csv << "target,attempt,converged,stop_reason,iterations,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,image_px,best_jaccard,success,failure\n";
  // The single-view assumption: the grasp's depth is the desired camera's distance to the
  // object's top (the table with no relief).
  const Eigen::Isometry3d oHd = PoseToMatrix(sim.desired);
  const double depth = (sim.table.relief_m - oHd.translation().z()) / oHd.linear().col(2).z();

  int attempts = 0, successes = 0, vs_failures = 0, grasp_failures = 0, total = static_cast<int>(picks.size()) * o.attempts;
  nlohmann::json per_target = nlohmann::json::array();
  // Where the loop ended, over every attempt: what the VS failures alone do not tell.
  int met_stop = 0;
  std::vector<double> final_mm, final_deg, final_px, iterations;
  std::array<std::vector<double>, 6> abs_error;
  for (size_t t = 0; t < picks.size(); ++t) {
    const CornellImage& im = ds.images[picks[t]];
    PlanarScene scene = MakePlanarScene(im.image_path, SceneKind::kSingle, o.width_m, sim.desired, sim.table.background);
    scene.relief_m = sim.table.relief_m;
    std::vector<Corners> labels;
    for (const Corners& c : im.positives) labels.push_back(TextureToTable(scene, c));
    int ok = 0;
    for (int a = 0; a < o.attempts; ++a) {
      Rng rng(Rng::Derive(sim.seed, 1000 * t + a));
      Pose6 start = sim.desired;
      for (int i = 0; i < 6; ++i) start[i] += o.start_sd[i] * rng.Normal();
      const ServoResult r = RunServo(scene, sim.camera, sim.desired, start, controller, sim.robot, sim.servo, sim.photo,
                                     rng.Next());
      const auto& e = r.final_error;
      const double mm = ErrorMm(e), deg = ErrorDeg(e);
      const bool vs_ok = r.converged && mm <= o.max_error_mm && deg <= o.max_error_deg;
      met_stop += r.converged;
      final_mm.push_back(mm);
      final_deg.push_back(deg);
      final_px.push_back(r.final_image_px);
      iterations.push_back(r.iterations);
      for (int i = 0; i < 6; ++i) abs_error[i].push_back(std::abs(e[i]));
      const Corners rect_px = detector(r.final_image);
      const GraspMatch m = MatchGrasp(ImageRectToTable(rect_px, sim.camera, r.final_pose, depth), labels, o.rule);
      const bool success = vs_ok && m.success;
      const std::string failure = success ? "" : !vs_ok ? "vs" : "grasp";
      ++attempts;
      successes += success;
      ok += success;
      vs_failures += failure == "vs";
      grasp_failures += failure == "grasp";
      csv << im.id << ',' << a << ',' << r.converged << ',' << r.stop_reason << ',' << r.iterations;
      for (double v : e) csv << ',' << v;
      csv << ',' << r.final_image_px << ',' << m.best_jaccard << ',' << success << ',' << failure << '\n';
      if (a == 0) {  // what the robot saw at the end: prediction red, labels blue
        cv::Mat view = r.final_image.clone();
        for (const Corners& c : im.positives) {
          std::vector<cv::Point> pts;
          for (const auto& p : c) {
            Eigen::Vector2d q;
            Project(sim.camera, r.final_pose, scene.ObjectAt(p.x, p.y), &q);
            pts.emplace_back(cvRound(q.x()), cvRound(q.y()));
          }
          DrawRect(view, pts, cv::Scalar(255, 80, 0));
        }
        std::vector<cv::Point> pred;
        for (const auto& p : rect_px) pred.emplace_back(cvRound(p.x), cvRound(p.y));
        DrawRect(view, pred, cv::Scalar(0, 0, 255));
        cv::imwrite(out_dir + "/target_" + std::to_string(im.id) + ".png", view);
      }
      if (progress) progress(attempts, total);
    }
    per_target.push_back({{"target", im.id}, {"category", im.category}, {"attempts", o.attempts}, {"successes", ok}});
  }
  return {{"attempts", attempts},
          {"successes", successes},
          {"success_rate", attempts ? static_cast<double>(successes) / attempts : 0.0},
          {"failures", {{"grasp", grasp_failures}, {"vs", vs_failures}}},
          {"final",
           {{"met_stop_rule", met_stop},
            {"within_max_error_mm",
             std::count_if(final_mm.begin(), final_mm.end(), [&](double mm) { return mm <= o.max_error_mm; })},
            {"median_mm", Median(final_mm)},
            {"median_deg", Median(final_deg)},
            {"median_px", Median(final_px)},
            {"median_abs",
             {{"x_mm", Median(abs_error[0])},
              {"y_mm", Median(abs_error[1])},
              {"z_mm", Median(abs_error[2])},
              {"alpha_deg", Median(abs_error[3])},
              {"beta_deg", Median(abs_error[4])},
              {"gamma_deg", Median(abs_error[5])}}},
            {"median_iterations", Median(iterations)}}},
          {"per_target", per_target}};
}

}  // namespace graspvs
