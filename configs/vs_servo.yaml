# VS Model 1 trained for the closed loop (scripts/vs_servo.sh: this dataset and training, then
# on-policy rounds), on a CPU (2 cores). Differs from configs/vs_quick.yaml in what the loop
# needs, not in the network:
#  - 32 photos, none showing an object of the grasp benchmark's 14 targets nor Table 8's, each
#    made into 6 scenes (scenes.copies) that vary what the experiments vary: the desired camera's
#    height (0.35-0.62 m) and tilt, the photo's width on the table (0.4-1.2 m) and its turn, and
#    the photo itself (crop, mirror, colour cast, another object pasted beside);
#  - a Low pose set of a few mm (the paper's: 10 mm, 1 deg), so that pairs near zero
#    displacement, where the loop spends its last iterations, are a third of the data;
#  - the relative loss (train.loss): each pair's error weighs against its own label, so the
#    network is as right in direction at 3 mm as at 80 mm (MSE lets the large pairs dominate).
# A variant measured and not adopted (docs/sim.md, 2026-12-22): the object off the reference
# view's centre (scenes.vary_shift 0.12, vary_reference_visible 0.7), farther on-policy starts and
# bfloat16 training: 101 min (this recipe: 104 on idle cores), but 36 VS failures on the benchmark instead of 2
# (`git show 966f4f8:configs/vs_servo.yaml`).
# Relief (the object box standing up to 8 cm tall: SETS="scenes.vary_relief_max=0.08"
# scripts/vs_servo.sh RUN) cut the benchmark's VS failures by a third on a short schedule
# (docs/sim.md, 2026-12-22); at this full schedule in bfloat16 it gave 19 VS failures at round 3
# against this recipe's 2 (docs/sim.md, "Relief at the full schedule"), so it is not in it.
#   build/graspvs vs-dataset make --config configs/vs_servo.yaml    # -> datasets/vs-servo
#   build/graspvs train --config configs/vs_servo.yaml              # -> runs/vs_servo
seed: 0
data:
  root: datasets/vs-servo
  split: pairs
  train_fraction: 0.92
  val_fraction: 0.05
  test_fraction: 0.03
scenes:
  textures:                 # Cornell objects 14-22 (z.txt): not among grasp-bench's 0-13
    - single:datasets/cornell-sample/pcd0153r.png
    - single:datasets/cornell-sample/pcd0155r.png
    - single:datasets/cornell-sample/pcd0157r.png
    - single:datasets/cornell-sample/pcd0159r.png
    - single:datasets/cornell-sample/pcd0161r.png
    - single:datasets/cornell-sample/pcd0163r.png
    - single:datasets/cornell-sample/pcd0165r.png
    - single:datasets/cornell-sample/pcd0167r.png
    - single:datasets/cornell-sample/pcd0169r.png
    - single:datasets/cornell-sample/pcd0171r.png
    - single:datasets/cornell-sample/pcd0173r.png
    - single:datasets/cornell-sample/pcd0175r.png
    - single:datasets/cornell-sample/pcd0177r.png
    - single:datasets/cornell-sample/pcd0179r.png
    - single:datasets/cornell-sample/pcd0181r.png
    - single:datasets/cornell-sample/pcd0183r.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/fruits.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/stuff.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/smarties.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/rubberwhale1.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/cards.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/box_in_scene.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/aloeL.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/blox.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/building.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/baboon.jpg
    - book:/usr/share/doc/opencv-doc/examples/data/graf1.png
    - book:/usr/share/doc/opencv-doc/examples/data/home.jpg
    - book:/usr/share/doc/opencv-doc/examples/data/sudoku.png
    - book:/usr/share/doc/opencv-doc/examples/data/leuvenA.jpg
    - book:/usr/share/doc/opencv-doc/examples/data/butterfly.jpg
    - glossy:/usr/share/doc/opencv-doc/examples/data/starry_night.jpg
  copies: 6                 # 192 scenes
  vary_height_min: 0.35
  vary_height_max: 0.62
  vary_width_min: 0.4
  vary_width_max: 1.2
  vary_turn_deg: 180
  vary_tilt_deg: 3
  vary_crop: 0.6
  vary_mirror: 0.5
  vary_colour_sd: 0.06
  vary_extra_object: 0.3
poses:
  high: 2304                # 12 per scene and set: 420 pairs per scene, 80,640 in all
  mid: 2304
  low: 2304
  high_sd: "0.080 0.080 0.060 5 5 5"
  mid_sd: "0.020 0.020 0.015 1.5 1.5 1.5"
  low_sd: "0.004 0.004 0.003 0.3 0.3 0.3"
model:
  name: vs1
  width: 320
  height: 180
optim:
  name: adam
  lr: 0.001
train:
  epochs: 8                 # round 0 of scripts/vs_servo.sh; the on-policy rounds fine-tune
  batch_size: 32
  log_every: 20
  loss: relative
  loss_floor: 0.3
eval:
  val_max_pairs: 1000
# The on-policy rounds (scripts/vs_servo.sh) drive the loop as the experiment configs do.
servo:
  antisymmetric: true
  lambda_linear: 2
  lambda_angular: 2
