# The small-dataset recipe on the paper's network (grasp_cnn), chosen by 5-fold object-wise
# cross-validation on the 85-image sample (docs/training.md: the ablation table and the command
# behind each row), never by a test image; configs/grasp_sample.yaml, the shipped recipe, is the
# same data side on the convolutional head (grasp_fcn). Beyond the paper's recipe (configs/grasp_paper_sample.yaml): every crop is
# rotated by any angle, scaled, mirrored and colour-jittered each epoch; it trains toward the
# positive nearest its prediction; the angle is encoded as (cos 2t, sin 2t); the learning rate
# decays on a cosine; 16 epochs of the quick config's crop grid; a whole image is predicted as the
# mean over 16 turned and mirrored views. Trains on the whole sample
# (one object held out to pick checkpoints/best.pt), so it has no test split: its accuracy on
# new objects is the cross-validation's. About 8 minutes on 2 cores.
#
#   build/graspvs train --config configs/grasp_sample_cnn.yaml --out runs/grasp_sample_cnn
#   build/graspvs cv --config configs/grasp_sample_cnn.yaml --folds 5 --out runs/cv/sample
data:
  split: ow
  train_fraction: 0.95
  val_fraction: 0.05
  test_fraction: 0.0
crop:
  stride: 40
model:
  angle: sincos
optim:
  lr_schedule: cosine
train:
  epochs: 16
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
