# A CPU-sized run on the bundled 85-image sample: under 2 minutes of training on 2 cores, so that
# scripts/quick.sh trains it image-wise and object-wise in about 4 in all. The paper's network and
# optimiser on a coarser offset grid (about 26 crops per image instead of 336) and a smaller batch,
# so that the run sees every training image many times in few steps; and what cross-validation
# chose for a small dataset (docs/training.md, row "all"): every crop rotated by any angle, scaled,
# mirrored and colour-jittered each epoch, trained toward the positive nearest its prediction,
# the angle as (cos 2t, sin 2t), and a whole image predicted as the mean over 16 turned and
# mirrored views. configs/grasp_sample.yaml trains the same recipe twice as long.
data:
  root: datasets/cornell-sample
  split: iw
  train_fraction: 0.80      # 5% validation (4 images) instead of the paper's 1% (1 image), so
  val_fraction: 0.05        # that checkpoints/best.pt is picked on more than one picture
crop:
  stride: 40
model:
  angle: sincos
train:
  epochs: 8
  batch_size: 32
  target: nearest
augment:
  rotation_deg: 180
  scale_min: 0.85
  scale_max: 1.15
  flip: true
  brightness: 0.1
  contrast: 0.2
  saturation: 0.2
predict:                    # a whole image: the window under 8 rotations x 2 mirrors, the answers averaged
  rotations: 8              # (chosen by cross-validation: docs/training.md, "test-time views")
  mirror: true
