# The main job (scripts/quick.sh): the shipped recipe's network and loss (configs/grasp_sample.yaml:
# grasp_fcn, three angle anchors per cell, a head of two 3x3 convolutions of 256) on half its
# schedule, with the quick split's held-out test images so that `eval` has something to score.
# Cross-validated like the others (docs/training.md, "The main job"), never tuned on a test image.
data:
  root: datasets/cornell-sample
  split: iw
  train_fraction: 0.85      # no validation split: the last epoch is kept (train.select), so held-out
  val_fraction: 0.0         # images would only be missing from training
  test_fraction: 0.15
crop:
  stride: 40
model:
  name: grasp_fcn
  hypotheses: 36
  angle_anchors: 3
  head_layers: 2
  head_channels: 256
  angle: sincos
optim:
  lr_schedule: cosine
train:
  epochs: 16
  batch_size: 32
  precision: auto
  hypothesis_assign: cell
  hypothesis_score_weight: 1
  select: last              # checkpoints/best.pt: the last epoch
augment:
  rotation_deg: 180
  scale_min: 0.85
  scale_max: 1.15
  flip: true
  brightness: 0.1
  contrast: 0.2
  saturation: 0.2
