# The shipped grasp recipe for a small dataset, chosen by 5-fold object-wise cross-validation on
# the 85-image sample (docs/training.md: the ablation table and the command behind each row),
# never by a test image. The network is grasp_fcn: the paper's conv trunk with a convolutional
# head that gives three rectangles and scores per cell of its 6 x 6 grid, one per angle anchor (0,
# 60, 120 degrees; docs/models.md); each trains toward the cell's grasps centred in it and nearest
# its angle, and the top-scored one is the answer, so one output is never pulled between two
# grasps. The data side is configs/grasp_sample_cnn.yaml's (the same
# recipe on the paper's network): every crop rotated by any angle, scaled, mirrored and
# colour-jittered each epoch, the angle as (cos 2t, sin 2t), a cosine learning rate; 32 epochs of
# the quick config's crop grid, the forward in bfloat16 where the CPU has AVX-512 BF16 and in
# float32 elsewhere (train.precision auto: emulated bfloat16 would take hours); one view of the
# whole image. Trained on every image and kept at its last epoch: picking the epoch on a
# one-object validation split cost 3.3 images of 85 (docs/training.md, "The last epoch"); an
# ensemble of three such models gained nothing (train.ensemble). Its accuracy on new objects is
# the cross-validation's (89.4 % object-wise, the mean of three seeds; image-wise 88.2 %, the
# mean of five seeds: docs/training.md, "A wider head"). About 6-12 minutes on 1 core with
# AVX-512 BF16, 16 on 2 cores of a CPU without it (float32).
#
#   build/graspvs train --config configs/grasp_sample.yaml --out runs/grasp_sample
#   build/graspvs cv --config configs/grasp_sample.yaml --folds 5 --out runs/cv/fcn
# scripts/quick.sh (the main job) trains this recipe too, at 16 epochs on 85 % of the images.
data:
  split: ow
  train_fraction: 1.0       # every image trains: nothing is held out to pick an epoch (train.select)
  val_fraction: 0.0
  test_fraction: 0.0
crop:
  stride: 40
model:
  name: grasp_fcn
  hypotheses: 36            # its 6 x 6 cells at crop.out_size 224
  angle_anchors: 3          # rectangles per cell (90.6 % against 84.7 % with 1: docs/training.md)
  head_layers: 2            # two 3x3 convolutions of 256 before the 1x1 output (docs/training.md,
  head_channels: 256        # "A wider head": image-wise 75.0 against 74.0 / 85 over five seeds)
  angle: sincos
optim:
  lr_schedule: cosine
train:
  epochs: 32
  batch_size: 32
  precision: auto           # bfloat16 on an AVX-512 BF16 CPU (the numbers below), else float32
  hypothesis_assign: cell
  hypothesis_score_weight: 1
  select: last              # checkpoints/best.pt: the last epoch (no validation split to pick by)
augment:
  rotation_deg: 180
  scale_min: 0.85
  scale_max: 1.15
  flip: true
  brightness: 0.1
  contrast: 0.2
  saturation: 0.2
