// Every config key and its default, in one place. Config files set only what differs; an
// unknown key is an error. Values here are the paper's (Ribeiro et al. 2021) where it gives one.
#include "graspvs/train/config.h"

namespace graspvs {

const char* DefaultConfigYaml() {
  return R"yaml(
seed: 0                     # seeds splits, crop targets, weights, shuffling and dropout
data:
  root: datasets/cornell-sample
  split: iw                 # iw (image-wise) | ow (object-wise)
  split_file: ""            # reuse this split file (from a run folder) instead of making one
  train_fraction: 0.84
  val_fraction: 0.01
  test_fraction: 0.15
crop:
  window: 320               # sliding window side, source px
  out_size: 224             # network input side
  stride: 10.2              # offset grid step, px: ~336 instances per image, as the paper
model:
  name: grasp_cnn
  dropout: 0.5
optim:
  name: nadam
  lr: 0.002
  beta1: 0.9
  beta2: 0.999
  eps: 1.0e-7
  schedule_decay: 0.004
train:
  epochs: 30
  batch_size: 144
  max_steps: 0              # stop after this many steps (0: no limit)
  loader_workers: 1         # threads cutting crops ahead of the optimiser
  log_every: 10             # steps between metrics.jsonl lines and progress updates
  checkpoint_every: 0       # steps between checkpoints/last.pt besides each epoch end (0: off)
eval:
  max_angle_deg: 30
  min_jaccard: 0.25
  overlays: 8               # overlay PNGs of test images written by eval
  latency_runs: 50          # batch-1 forward passes timed (median reported)
)yaml";
}

}  // namespace graspvs
