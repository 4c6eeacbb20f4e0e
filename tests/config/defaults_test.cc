// Each default is written once in the YAML schema (config/defaults.cc) and once as a struct
// initialiser, where code that has no config (tests, benchmarks, library users) gets it: this
// test holds the two the same, so neither can drift.
#include <gtest/gtest.h>

#include "graspvs/config/config.h"
#include "graspvs/config/grasp_config.h"
#include "graspvs/config/vs_config.h"
#include "graspvs/sim/grasp_bench.h"
#include "graspvs/sim/onpolicy.h"
#include "graspvs/sim/sim_config.h"

namespace graspvs {
namespace {

#define EXPECT_FIELD(read, field) EXPECT_EQ(read.field, Default.field) << #field

TEST(Defaults, GraspConfigIsTheStructs) {
  const GraspTrainConfig r = ReadGraspConfig(Config::Defaults());
  const GraspTrainConfig Default;
  EXPECT_FIELD(r, seed);
  EXPECT_FIELD(r, data_root);
  EXPECT_FIELD(r, split_file);
  EXPECT_FIELD(r, split.mode);
  EXPECT_FIELD(r, split.train);
  EXPECT_FIELD(r, split.val);
  EXPECT_FIELD(r, split.test);
  EXPECT_FIELD(r, crop.window);
  EXPECT_FIELD(r, crop.out_size);
  EXPECT_FIELD(r, crop.stride);
  EXPECT_FIELD(r, augment.rotation_deg);
  EXPECT_FIELD(r, augment.scale_min);
  EXPECT_FIELD(r, augment.scale_max);
  EXPECT_FIELD(r, augment.flip);
  EXPECT_FIELD(r, augment.brightness);
  EXPECT_FIELD(r, augment.contrast);
  EXPECT_FIELD(r, augment.saturation);
  EXPECT_FIELD(r, predict.rotations);
  EXPECT_FIELD(r, predict.mirror);
  EXPECT_FIELD(r, model.name);
  EXPECT_FIELD(r, model.input_size);
  EXPECT_FIELD(r, model.dropout);
  EXPECT_FIELD(r, model.angle);
  EXPECT_FIELD(r, codec.size);
  EXPECT_FIELD(r, codec.angle);
  EXPECT_FIELD(r, optim.name);
  EXPECT_FIELD(r, optim.lr);
  EXPECT_FIELD(r, optim.beta1);
  EXPECT_FIELD(r, optim.beta2);
  EXPECT_FIELD(r, optim.eps);
  EXPECT_FIELD(r, optim.schedule_decay);
  EXPECT_FIELD(r, optim.lr_schedule);
  EXPECT_FIELD(r, train.epochs);
  EXPECT_FIELD(r, train.batch_size);
  EXPECT_FIELD(r, train.max_steps);
  EXPECT_FIELD(r, train.loader_workers);
  EXPECT_FIELD(r, train.log_every);
  EXPECT_FIELD(r, train.checkpoint_every);
  EXPECT_FIELD(r, train.select);
  EXPECT_FIELD(r, train.init);
  EXPECT_FIELD(r, train.precision);
  EXPECT_FIELD(r, loss);
  EXPECT_FIELD(r, target);
  EXPECT_FIELD(r, eval.rule.max_angle_deg);
  EXPECT_FIELD(r, eval.rule.min_jaccard);
  EXPECT_FIELD(r, eval.overlays);
  EXPECT_FIELD(r, eval.latency_runs);
}

TEST(Defaults, VsTrainConfigIsTheStructs) {
  // A VS model's defaults: the schema's, with VsDefaultConfigYaml over them.
  const VsTrainConfig r = ReadVsTrainConfig(Config::FromYaml("model: {name: vs1}", "test"));
  const VsTrainConfig Default;
  {
    EXPECT_FIELD(r, seed);
    EXPECT_FIELD(r, data_root);
    EXPECT_FIELD(r, split.mode);
    EXPECT_FIELD(r, split.train);
    EXPECT_FIELD(r, split.val);
    EXPECT_FIELD(r, split.test);
    EXPECT_FIELD(r, model_name);
    EXPECT_FIELD(r, model.width);
    EXPECT_FIELD(r, model.height);
    EXPECT_FIELD(r, model.dropout);
    EXPECT_FIELD(r, model.corr_max_displacement);
    EXPECT_FIELD(r, model.corr_stride);
    EXPECT_FIELD(r, scale[0]);
    EXPECT_FIELD(r, scale[1]);
    EXPECT_FIELD(r, optim.name);
    EXPECT_FIELD(r, optim.lr);
    EXPECT_FIELD(r, optim.beta1);
    EXPECT_FIELD(r, optim.beta2);
    EXPECT_FIELD(r, optim.eps);
    EXPECT_FIELD(r, optim.lr_schedule);
    EXPECT_FIELD(r, train.epochs);
    EXPECT_FIELD(r, train.batch_size);
    EXPECT_FIELD(r, loss);
    EXPECT_FIELD(r, loss_floor);
    EXPECT_FIELD(r, latency_runs);
    EXPECT_FIELD(r, eval_max_pairs);
    EXPECT_FIELD(r, val_max_pairs);
  }
}

TEST(Defaults, VsMakeOptionsAreTheStructs) {
  const VsMakeOptions r = ReadVsMakeOptions(Config::Defaults());
  const VsMakeOptions Default;
  EXPECT_FIELD(r, seed);
  EXPECT_EQ(r.scenes.size(), 20u);  // the photo list is the schema's alone (the struct has none)
  EXPECT_FIELD(r, table.width_m);
  EXPECT_FIELD(r, table.background);
  EXPECT_FIELD(r, min_visible);
  EXPECT_FIELD(r, camera.width);
  EXPECT_FIELD(r, camera.height);
  EXPECT_FIELD(r, camera.fx);
  EXPECT_FIELD(r, camera.fy);
  EXPECT_FIELD(r, camera.cx);
  EXPECT_FIELD(r, camera.cy);
  EXPECT_FIELD(r, poses.reference);
  EXPECT_FIELD(r, poses.sd);
  EXPECT_FIELD(r, poses.count);
  EXPECT_FIELD(r, photo.brightness_sd);
  EXPECT_FIELD(r, photo.offset_sd);
  EXPECT_FIELD(r, photo.shadow_probability);
  EXPECT_FIELD(r, photo.shadow_darkness);
  EXPECT_FIELD(r, photo.noise_sd);
  EXPECT_FIELD(r, photo.specular);
  EXPECT_FIELD(r, vary.copies);
  EXPECT_FIELD(r, vary.height_min);
  EXPECT_FIELD(r, vary.height_max);
  EXPECT_FIELD(r, vary.width_min);
  EXPECT_FIELD(r, vary.width_max);
  EXPECT_FIELD(r, vary.turn_deg);
  EXPECT_FIELD(r, vary.tilt_sd_deg);
  EXPECT_FIELD(r, vary.crop);
  EXPECT_FIELD(r, vary.mirror);
  EXPECT_FIELD(r, vary.colour_sd);
  EXPECT_FIELD(r, vary.extra_object);
}

TEST(Defaults, OnPolicyOptionsAreTheStruct) {
  const OnPolicyOptions r = ReadOnPolicyOptions(Config::Defaults());
  const OnPolicyOptions Default;
  EXPECT_FIELD(r, episodes);
  EXPECT_FIELD(r, max_iterations);
  EXPECT_FIELD(r, keep_every);
  EXPECT_FIELD(r, desired_views);
  EXPECT_FIELD(r, desired_sd);
  EXPECT_FIELD(r, start_sd);
  EXPECT_FIELD(r, min_visible);
}

TEST(Defaults, SimConfigIsTheStructs) {
  const SimConfig r = ReadSimConfig(Config::Defaults());
  const SimConfig Default;
  EXPECT_FIELD(r, seed);
  EXPECT_FIELD(r, robot.period_s);
  EXPECT_FIELD(r, robot.max_linear);
  EXPECT_FIELD(r, robot.max_angular_deg);
  EXPECT_FIELD(r, robot.noise_linear);
  EXPECT_FIELD(r, robot.noise_angular_deg);
  EXPECT_FIELD(r, robot.latency_steps);
  EXPECT_FIELD(r, servo.lambda_linear);
  EXPECT_FIELD(r, servo.lambda_angular);
  EXPECT_FIELD(r, servo.stop_l1);
  EXPECT_FIELD(r, servo.stop_window);
  EXPECT_FIELD(r, servo.max_iterations);
  EXPECT_FIELD(r, servo.min_seconds);
  EXPECT_FIELD(r, servo.lost_fraction);
  EXPECT_FIELD(r, controller);
  EXPECT_FIELD(r, antisymmetric);
  EXPECT_FIELD(r, scene_kind);
  EXPECT_FIELD(r, scene_path);
  EXPECT_FIELD(r, desired);
  EXPECT_FIELD(r, start);
  EXPECT_FIELD(r, photometric);
  EXPECT_FIELD(r, camera.fx);
  EXPECT_FIELD(r, table.width_m);
  EXPECT_FIELD(r, table.background);
  EXPECT_FIELD(r, motion);
  EXPECT_FIELD(r, motion_jump.x());
  EXPECT_FIELD(r, motion_jump.y());
  EXPECT_FIELD(r, motion_jump_s);
  EXPECT_FIELD(r, motion_speed_y);
  EXPECT_FIELD(r, motion_stop_s);
}

TEST(Defaults, GraspBenchOptionsAreTheStructs) {
  const GraspBenchOptions r = ReadGraspBenchOptions(Config::Defaults());
  const GraspBenchOptions Default;
  EXPECT_FIELD(r, root);
  EXPECT_FIELD(r, targets);
  EXPECT_FIELD(r, attempts);
  EXPECT_FIELD(r, start_sd);
  EXPECT_FIELD(r, width_m);
  EXPECT_FIELD(r, max_error_mm);
  EXPECT_FIELD(r, max_error_deg);
  EXPECT_FIELD(r, rule.max_angle_deg);
  EXPECT_FIELD(r, rule.min_jaccard);
}

}  // namespace
}  // namespace graspvs
