#include "graspvs/sim/servo.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <cmath>
#include <filesystem>

#include "graspvs/common/rng.h"
#include "graspvs/data/vs_make.h"
#include "graspvs/sim/grasp_bench.h"
#include "graspvs/sim/servo_report.h"
#include "graspvs/sim/sim_config.h"
#include "graspvs/config/config.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace graspvs {
namespace {

const Pose6 kDesired{0.288, 0.344, 0.532, 175.8, -5.5, 90.0};

PlanarScene Scene() {
  const std::string path = test::SampleDir() + "/pcd0110r.png";
  return MakePlanarScene(path, SceneKind::kSingle, 1.0, kDesired, 96);
}

PhotometricOptions NoPhoto() {
  return PhotometricOptions().WithoutVariation();
}

double PositionMm(const std::array<double, 6>& e) { return std::hypot(e[0], e[1], e[2]); }
double AngleDeg(const std::array<double, 6>& e) { return std::max({std::abs(e[3]), std::abs(e[4]), std::abs(e[5])}); }

// The simulator's own check: PBVS on the true pose converges to a fraction of a millimetre.
TEST(Servo, PbvsConvergesFromRandomStarts) {
  const PlanarScene scene = Scene();
  ServoOptions servo;
  servo.stop_l1 = 0.01;
  Rng rng(1);
  for (int trial = 0; trial < 8; ++trial) {
    Pose6 start = kDesired;
    for (int a = 0; a < 6; ++a) start[a] += (a < 3 ? 0.05 : 2.0) * rng.Normal();
    const ServoResult r = RunServo(scene, CameraIntrinsics{}, kDesired, start, PbvsController(), RobotOptions{},
                                   servo, NoPhoto(), trial);
    ASSERT_TRUE(r.converged) << r.stop_reason;
    EXPECT_LT(PositionMm(r.final_error), 0.5);
    EXPECT_LT(AngleDeg(r.final_error), 0.05);
    // The initial error shrinks exponentially: from tens of mm to the stop in a few seconds.
    EXPECT_GT(PositionMm(r.steps.front().error), 10 * PositionMm(r.final_error));
    EXPECT_LT(r.sim_seconds, 15);
  }
}

// A biased controller stops short of the target; run both ways round, the bias cancels and
// the loop converges; PBVS, antisymmetrized, keeps its angular part exactly.
TEST(Servo, AntisymmetrizedCancelsABias) {
  const PlanarScene scene = Scene();
  Twist bias;
  bias << 0.004, -0.003, 0.002, 0.01, -0.01, 0.005;
  const VsController pbvs = PbvsController();
  const VsController biased = [&](const cv::Mat& d, const cv::Mat& c, const Eigen::Isometry3d& dHc) {
    return Twist(pbvs(d, c, dHc) + bias);
  };
  Pose6 start = kDesired;
  start[0] += 0.03, start[1] -= 0.02, start[5] += 2;
  ServoOptions servo;
  servo.stop_l1 = 0.01;
  servo.max_iterations = 600;
  const ServoResult off = RunServo(scene, CameraIntrinsics{}, kDesired, start, biased, RobotOptions{}, servo,
                                   NoPhoto(), 0);
  EXPECT_GT(PositionMm(off.final_error), 3.0);  // settles where pbvs = -bias: about 4-5 mm away
  const ServoResult on = RunServo(scene, CameraIntrinsics{}, kDesired, start, Antisymmetrized(biased),
                                  RobotOptions{}, servo, NoPhoto(), 0);
  ASSERT_TRUE(on.converged) << on.stop_reason;
  EXPECT_LT(PositionMm(on.final_error), 0.5);
  EXPECT_LT(AngleDeg(on.final_error), 0.05);

  const Eigen::Isometry3d dHc = PoseToMatrix(kDesired).inverse() * PoseToMatrix(start);
  const Twist a = Antisymmetrized(pbvs)(cv::Mat(), cv::Mat(), dHc), p = pbvs(cv::Mat(), cv::Mat(), dHc);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(a[i], p[i], 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], p[i], 0.05 * p.head<3>().norm());  // first order
}

// The image error: zero at the desired pose, f t / Z for a sideways translation, and far smaller
// for the orbit about the viewed point that a plane cannot tell from a translation.
TEST(Servo, ImageErrorPx) {
  const PlanarScene scene = Scene();
  const CameraIntrinsics k;
  EXPECT_NEAR(ImageErrorPx(scene, k, kDesired, kDesired), 0, 1e-9);
  const Eigen::Isometry3d oHd = PoseToMatrix(kDesired);
  const double depth = kDesired[2] / std::abs(oHd.linear()(2, 2));  // along the optical axis to z = 0
  const double theta = M_PI / 180, side = depth * std::tan(theta);  // 1 deg
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = Eigen::Vector3d(side, 0, 0);
  const double translated = ImageErrorPx(scene, k, MatrixToPose(oHd * shift), kDesired);
  EXPECT_NEAR(translated, k.fx * side / depth, 0.15 * k.fx * side / depth);  // ~8 px
  // Orbit: rotate about the camera's y axis around the point `depth` ahead.
  Eigen::Isometry3d orbit = Eigen::Isometry3d::Identity();
  orbit.translate(Eigen::Vector3d(0, 0, depth));
  orbit.rotate(Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitY()));
  orbit.translate(Eigen::Vector3d(0, 0, -depth));
  const Pose6 orbited = MatrixToPose(oHd * orbit);
  EXPECT_GT(PositionMm(PoseError(orbited, kDesired)), 0.9 * 1000 * side);  // as far in position...
  EXPECT_LT(ImageErrorPx(scene, k, orbited, kDesired), translated / 3);     // ...and far less in the image
}

TEST(Servo, SaturationLatencyAndNoise) {
  const PlanarScene scene = Scene();
  Pose6 start = kDesired;
  start[0] += 0.12;
  RobotOptions robot;
  robot.max_linear = 0.05;
  ServoOptions servo;
  servo.stop_l1 = 0.02;
  const ServoResult r = RunServo(scene, CameraIntrinsics{}, kDesired, start, PbvsController(), robot, servo, NoPhoto(), 0);
  ASSERT_TRUE(r.converged);
  for (const ServoStep& s : r.steps) EXPECT_LE(s.u.head<3>().norm(), 0.05 + 1e-12);
  EXPECT_GT(r.sim_seconds, 0.12 / 0.05 * 0.5);  // the cap slows the approach
  // Latency: the first commands do nothing (the camera has not moved after 3 periods).
  robot = RobotOptions{};
  robot.latency_steps = 3;
  const ServoResult late = RunServo(scene, CameraIntrinsics{}, kDesired, start, PbvsController(), robot, servo, NoPhoto(), 0);
  EXPECT_EQ(late.steps[3].pose, late.steps[0].pose);
  EXPECT_NE(late.steps[4].pose, late.steps[0].pose);
  EXPECT_TRUE(late.converged);
  // Actuation noise: still converges, to a looser error.
  robot = RobotOptions{};
  robot.noise_linear = 0.002;
  robot.noise_angular_deg = 0.1;
  servo.stop_l1 = 0.5;
  const ServoResult noisy = RunServo(scene, CameraIntrinsics{}, kDesired, start, PbvsController(), robot, servo, NoPhoto(), 0);
  EXPECT_TRUE(noisy.converged);
  EXPECT_LT(PositionMm(noisy.final_error), 5);
}

TEST(Servo, LostTargetAndMaxIterations) {
  const PlanarScene scene = Scene();
  // A controller that drives sideways off the table: the target leaves the view.
  const VsController away = [](const cv::Mat&, const cv::Mat&, const Eigen::Isometry3d&) {
    Twist v = Twist::Zero();
    v[0] = 0.2;
    return v;
  };
  ServoResult r = RunServo(scene, CameraIntrinsics{}, kDesired, kDesired, away, RobotOptions{}, ServoOptions{}, NoPhoto(), 0);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.stop_reason, "target_lost");
  ServoOptions few;
  few.max_iterations = 5;
  Pose6 start = kDesired;
  start[2] += 0.05;
  r = RunServo(scene, CameraIntrinsics{}, kDesired, start, PbvsController(), RobotOptions{}, few, NoPhoto(), 0);
  EXPECT_EQ(r.stop_reason, "max_iterations");
  EXPECT_EQ(r.iterations, 5);
}

TEST(Servo, PbvsFollowsAMovingTarget) {
  const PlanarScene scene = Scene();
  const Config c = Config::Load("", {"servo.motion=moving", "servo.motion_jump=0.03 0", "servo.motion_jump_s=0.5",
                                     "servo.motion_speed_y=0.02", "servo.motion_stop_s=2.5"});
  const SimConfig sim = ReadSimConfig(c);
  const TargetMotion motion = sim.Motion();
  ASSERT_TRUE(motion);
  EXPECT_EQ(motion(0.4), Eigen::Vector2d(0, 0));
  EXPECT_TRUE(motion(1.5).isApprox(Eigen::Vector2d(0.03, 0.02)));
  EXPECT_TRUE(motion(9).isApprox(Eigen::Vector2d(0.03, 0.04)));
  ServoOptions servo = sim.servo;
  EXPECT_EQ(servo.min_seconds, 2.5);
  servo.stop_l1 = 0.01;
  const ServoResult r = RunServo(scene, CameraIntrinsics{}, kDesired, kDesired, PbvsController(), RobotOptions{},
                                 servo, NoPhoto(), 0, motion);
  ASSERT_TRUE(r.converged);
  EXPECT_GT(r.sim_seconds, 2.5);  // it cannot stop while the target moves
  EXPECT_LT(PositionMm(r.final_error), 0.5);  // relative to the moved target
  EXPECT_NEAR(r.final_pose[0], kDesired[0] + 0.03, 1e-3);
  EXPECT_NEAR(r.final_pose[1], kDesired[1] + 0.04, 1e-3);
}

TEST(Servo, ReportFiles) {
  test::TempDir t;
  Pose6 start = kDesired;
  start[1] -= 0.04;
  const ServoResult r = RunServo(Scene(), CameraIntrinsics{}, kDesired, start, PbvsController(), RobotOptions{},
                                 ServoOptions{}, PhotometricOptions{}, 0);
  WriteServoReport(r, kDesired, t / "out");
  for (const std::string f : {"trajectory.csv", "position.png", "orientation.png", "trajectory_3d.png", "control.png",
                        "strip.png", "desired.png", "final.png", "servo.json"})
    EXPECT_TRUE(fs::exists(t / "out/" + f)) << f;
  const nlohmann::json j = ServoSummary(r);
  EXPECT_EQ(j["iterations"], r.iterations);
  EXPECT_GT(j["loop_hz"].get<double>(), 0);
  EXPECT_NEAR(j["final_error"]["y_mm"].get<double>(), r.final_error[1], 1e-12);
}

TEST(GraspBench, TableMappingInvertsProjection) {
  const PlanarScene scene = Scene();
  const CameraIntrinsics k;
  // A table rectangle seen from the desired pose, mapped back at the true depth of its centre.
  const Corners table{{{0.30, 0.33}, {0.34, 0.33}, {0.34, 0.35}, {0.30, 0.35}}};
  Corners px;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d q;
    ASSERT_TRUE(Project(k, kDesired, Eigen::Vector3d(table[i].x, table[i].y, 0), &q));
    px[i] = {q.x(), q.y()};
  }
  const Eigen::Isometry3d H = PoseToMatrix(kDesired);
  const double depth = (H.inverse() * Eigen::Vector3d(0.32, 0.34, 0)).z();
  const Corners back = ImageRectToTable(px, k, kDesired, depth);
  // A 5-degree tilt makes depth vary over the rectangle: a millimetre or so, no more.
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(back[i].x, table[i].x, 2e-3);
    EXPECT_NEAR(back[i].y, table[i].y, 2e-3);
  }
  EXPECT_GT(Jaccard(back, table), 0.85);
}

// With PBVS and a detector that returns a labelled grasp (as the desired view shows it), every
// attempt succeeds: the world mapping and the matching agree with the labels. Turned by 60
// degrees, every attempt fails, on the grasp.
TEST(GraspBench, PerfectAndWrongDetectors) {
  test::TempDir t;
  const Config c = Config::Load("", {"grasp_bench.root=" + test::SampleDir(), "grasp_bench.targets=1",
                                     "grasp_bench.attempts=3", "servo.stop_l1=0.01"});
  const SimConfig sim = ReadSimConfig(c);
  const GraspBenchOptions o = ReadGraspBenchOptions(c);
  const CornellImage im = LoadCornell(test::SampleDir()).images[0];  // the first target
  const PlanarScene scene = MakePlanarScene(im.image_path, SceneKind::kSingle, o.width_m, sim.desired, sim.table.background);
  auto detector = [&](double turn_deg) -> GraspDetector {
    return [&, turn_deg](const cv::Mat&) {
      GraspRect g = FromCorners(im.positives[0]);
      g.theta += turn_deg * M_PI / 180;
      const Corners tex = ToCorners(g);
      Corners px;
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector2d q;
        Project(sim.camera, sim.desired, scene.TableAt(tex[i].x, tex[i].y), &q);
        px[i] = {q.x(), q.y()};
      }
      return px;
    };
  };
  nlohmann::json r = RunGraspBench(sim, o, PbvsController(), detector(0), t / "good");
  EXPECT_EQ(r["attempts"], 3);
  EXPECT_EQ(r["successes"], 3) << r.dump();
  EXPECT_TRUE(fs::exists(t / "good/attempts.csv"));
  EXPECT_TRUE(fs::exists(t / "good/target_100.png"));
  // PBVS ends every attempt at the desired pose (within 0.1 mm), under the stop rule.
  const nlohmann::json& f = r["final"];
  EXPECT_EQ(f["met_stop_rule"], 3) << f.dump();
  EXPECT_EQ(f["within_max_error_mm"], 3);
  EXPECT_GT(f["median_mm"].get<double>(), 0);
  EXPECT_LT(f["median_mm"].get<double>(), 0.5);
  EXPECT_LT(f["median_deg"].get<double>(), 0.05);
  EXPECT_LT(f["median_px"].get<double>(), 0.5);
  EXPECT_LE(f["median_abs"]["x_mm"].get<double>(), f["median_mm"].get<double>() + 1e-12);
  EXPECT_GT(f["median_iterations"].get<double>(), 10);
  EXPECT_LT(f["median_iterations"].get<double>(), sim.servo.max_iterations);
  r = RunGraspBench(sim, o, PbvsController(), detector(60), t / "bad");
  EXPECT_EQ(r["successes"], 0);
  EXPECT_EQ(r["failures"]["grasp"], 3);
  EXPECT_EQ(r["failures"]["vs"], 0);
}

// The object standing 8 cm tall (scenes.relief_m): PBVS still ends at the desired pose, and the
// grasp seen on the box's top is cast to the top's depth, so a labelled grasp as the desired
// view shows it succeeds every time and matches as well as on the flat photo (cast to the
// table's depth it would come out 18 % too large: a Jaccard near 0.7).
TEST(GraspBench, ReliefCastsTheGraspToTheObjectsTop) {
  test::TempDir t;
  std::array<double, 2> jaccard{};
  for (int relief = 0; relief < 2; ++relief) {
    const Config c = Config::Load("", {"grasp_bench.root=" + test::SampleDir(), "grasp_bench.targets=1",
                                       "grasp_bench.attempts=3", "servo.stop_l1=0.01",
                                       relief ? "scenes.relief_m=0.08" : "scenes.relief_m=0"});
    const SimConfig sim = ReadSimConfig(c);
    ASSERT_EQ(sim.table.relief_m, relief ? 0.08 : 0);
    const GraspBenchOptions o = ReadGraspBenchOptions(c);
    const CornellImage im = LoadCornell(test::SampleDir()).images[0];
    PlanarScene scene = MakePlanarScene(im.image_path, SceneKind::kSingle, o.width_m, sim.desired, sim.table.background);
    scene.relief_m = sim.table.relief_m;
    const GraspDetector as_seen = [&](const cv::Mat&) {
      Corners px;
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector2d q;
        Project(sim.camera, sim.desired, scene.ObjectAt(im.positives[0][i].x, im.positives[0][i].y), &q);
        px[i] = {q.x(), q.y()};
      }
      return px;
    };
    const std::string out = t / ("relief" + std::to_string(relief));
    const nlohmann::json r = RunGraspBench(sim, o, PbvsController(), as_seen, out);
    EXPECT_EQ(r["successes"], 3) << r.dump();
    std::ifstream csv(out + "/attempts.csv");
    std::string line;
    std::getline(csv, line);
    int rows = 0;
    while (std::getline(csv, line)) {  // ...,best_jaccard,success,failure (empty)
      std::vector<std::string> cells;
      std::stringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
      ASSERT_EQ(cells.size(), 14u) << line;
      jaccard[relief] += std::stod(cells[12]) / 3;
      ++rows;
    }
    EXPECT_EQ(rows, 3);
  }
  EXPECT_GT(jaccard[0], 0.85);
  EXPECT_GT(jaccard[1], 0.85);  // (0.93 flat, 0.90 on the top: the fixed depth, nearer, errs more at the tilt)
}

// Poses a loop cannot start from are one error naming the key, before anything runs.
TEST(Servo, PosesThatCannotServoAreNamed) {
  SimConfig sim;
  EXPECT_EQ(sim.Validate(), "");
  sim.desired[2] = -0.1;  // below the table
  EXPECT_EQ(sim.Validate().rfind("servo.desired must look down at the table", 0), 0u) << sim.Validate();
  sim = SimConfig();
  sim.table.relief_m = 0.2;
  sim.start[2] = 0.22;  // just above the box's top
  EXPECT_EQ(sim.Validate().rfind("servo.start must be at least 5 cm above the object's top", 0), 0u) << sim.Validate();
  sim = SimConfig();
  sim.start = {0.288, 0.344, 0.532, 0, 0, 0};  // looking up
  EXPECT_EQ(sim.Validate().rfind("servo.start must look down at the table", 0), 0u) << sim.Validate();
  const PlanarScene scene = Scene();
  const CameraIntrinsics k;
  ServoOptions servo;
  EXPECT_EQ(ServoPosesError(scene, k, kDesired, kDesired, servo), "");
  Pose6 away = kDesired;
  away[0] += 2;  // two metres aside: the object out of view
  EXPECT_EQ(ServoPosesError(scene, k, kDesired, away, servo).rfind("servo.start shows 0 %", 0), 0u);
  EXPECT_EQ(ServoPosesError(scene, k, away, kDesired, servo).rfind("servo.desired shows 0 %", 0), 0u);
}

}  // namespace
}  // namespace graspvs
