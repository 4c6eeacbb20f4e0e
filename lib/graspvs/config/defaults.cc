// Every config key and its default, in one place. Config files set only what differs; an
// unknown key is an error. Values here are the paper's (Ribeiro et al. 2021) where it gives one.
#include "graspvs/config/config.h"

namespace graspvs {

const char* DefaultConfigYaml() {
  return R"yaml(
seed: 0                     # seeds splits, crop targets, weights, shuffling and dropout
data:
  root: datasets/cornell-sample  # a Cornell folder (grasp) or a VS dataset folder (vs1..vs4)
  split: iw                 # grasp: iw (image-wise) | ow (object-wise); VS: pairs | scenes
  # (a VS model's own defaults for data.*, optim.* and train.*: VsDefaultConfigYaml below)
  split_file: ""            # reuse this split file (from a run folder) instead of making one
  train_fraction: 0.84
  val_fraction: 0.01
  test_fraction: 0.15
crop:
  window: 320               # sliding window side, source px
  out_size: 224             # network input side
  stride: 10.2              # offset grid step, px: ~336 instances per image, as the paper
model:
  name: grasp_cnn           # grasp_cnn | grasp_fcn | vs1 | vs2 | vs3 | vs4 (a VS model trains on a VS dataset)
  dropout: 0.5
  angle: theta              # grasp CNN: theta (the paper's 5 outputs) | sincos (cos 2t, sin 2t: 6)
  hypotheses: 1             # grasp CNN: 1 (the paper's one rectangle) | K: K rectangles with a score each
  angle_anchors: 1          # grasp_fcn: rectangles per cell, anchor a for grasps nearest a * 180 / A deg
  head_channels: 128        # grasp_fcn: channels of each 3x3 convolution of its head...
  head_layers: 1            # ...and how many (before the 1x1 output)
  width: 640                # VS models: input size; views are resized to it (INTER_AREA)
  height: 360
  linear_scale: 100         # VS network output per m/s of the label: outputs in cm/s
  angular_scale: 57.29577951308232  # per rad/s: outputs in deg/s
  corr_max_displacement: 4  # vs4: correlation displacements +-max feature cells...
  corr_stride: 2            # ...in steps of stride ((2 max / stride + 1)^2 channels)
  fine_grid: false          # vs1: no pool after conv3 (conv4's map 9x4 at 320x180, not 4x1)
optim:
  name: nadam
  lr: 0.002
  beta1: 0.9
  beta2: 0.999
  eps: 1.0e-7
  schedule_decay: 0.004
  lr_schedule: constant     # constant (the paper) | cosine: lr * (1 + cos(pi step / steps)) / 2
train:
  epochs: 30
  batch_size: 144
  max_steps: 0              # stop after this many steps (0: no limit)
  loader_workers: 1         # threads cutting crops ahead of the optimiser
  log_every: 10             # steps between metrics.jsonl lines and progress updates
  checkpoint_every: 0       # steps between checkpoints/last.pt besides each epoch end (0: off)
  select: val               # the epoch checkpoints/best.pt (the weights a run folder stands for) holds:
                            # val (the best validation score; the last epoch if there is no
                            # validation split) | last (the last epoch, whatever validation says)
  precision: float32        # float32 | bfloat16 | auto: convolutions and matrix products of the training
                            # forward in bfloat16 (CPU autocast; weights, optimiser, batch norm and
                            # loss stay float32; evaluation float32); fast on AVX-512 BF16 CPUs only,
                            # so auto is bfloat16 there and float32 elsewhere (the log says which)
  init: ""                  # start from these weights (.pt or run folder, same model): fine-tuning
  device: cpu               # cpu | cuda | cuda:N: where the model, its batches and the optimiser live;
                            # cuda needs a LibTorch built with CUDA (Debian's is CPU-only: refused
                            # with a message) and one process (no NCCL here); untested on a GPU
  collective_timeout_s: 300 # data-parallel (--nproc, torchrun variables): how long the ranks wait
                            # to meet and, at most, for one another in a step (a dead rank: at once)
  loss: mse                 # VS models: mse (the paper) | relative: each pair's squared error
  loss_floor: 0.3           # over |label|^2 + loss_floor^2 (labels in cm/s, deg/s); grasp CNN:
                            # mse (the paper) | l1: the rectangle's absolute errors (scores stay BCE)
  target: fixed             # grasp CNN: fixed (the paper: one positive drawn per instance, kept) |
                            # nearest (the positive nearest the prediction: a min over the image's) |
                            # central (every crop of an image: its positive nearest their mean centre)
  weight_position: 1.0       # grasp CNN: each output's weight in the MSE (1, 1, 1: the paper's):
  weight_size: 1.0           # x, y; w, h; the angle's output(s). In codec units a 15 px miss of
  weight_angle: 1.0          # the centre costs about as much as a 3 deg turn (docs/training.md)
  hypothesis_relax: 0.05     # model.hypotheses > 1: the losers' share of the rectangle loss
  hypothesis_score_weight: 0.05  # and the weight of the scores' cross-entropy (toward the winner)
  hypothesis_assign: winner  # winner (the cheapest rectangle trains) | cell (K = G x G: rectangle k
                             # answers for the grasps centred in cell k of a grid over the input)
  hypothesis_score_quality: 0  # cell: 0, a cell's score target is 1 when it holds a grasp's centre;
                             # q > 0, exp(-cost / q) of its rectangle's cost to that grasp (its fit)
  hypothesis_cover: 0        # cell: f > 0, a cell also answers for the grasps whose rectangle, shrunk
                             # by f, covers its middle (cells between grasps hold none); 0: off
  ensemble: 1                # grasp CNN: N > 1 trains N models (seeds seed .. seed + N - 1, the same
                             # splits) into RUN/member_<k>/; readers of RUN average their outputs
augment:                    # training inputs (data/augment.h); these values: off (the paper)
  rotation_deg: 0           # grasp crops: rotation uniform in [-r, r] deg (180: any angle)
  scale_min: 1.0            # grasp crops: content scale uniform in [scale_min, scale_max]
  scale_max: 1.0
  flip: false               # mirror left-right with probability 1/2; a VS pair: both views, and
                            # up-down too, each with probability 1/2 (the label mirrored with them)
  shift_px: 0               # grasp crops: the window's centre moved uniform in [-s, s] source px
                            # per axis (positives are still shifted back inside the crop)
  brightness: 0             # offset uniform in [-b, b] * 255
  contrast: 0               # gain about the mean uniform in [1 - c, 1 + c]
  saturation: 0             # colour about the grey uniform in [1 - s, 1 + s]
  channel_shuffle: false    # the colour channels in a random order
  invert: 0                 # the negative image with this probability
                            # (a VS pair: one draw for both views, so its label holds)
# The VS dataset generator (graspvs vs-dataset make): real photos laid on the table (z = 0)
# and seen by a simulated eye-in-hand camera. `kind:path`, kind single | multiple | book | glossy,
# or leaves:<seed> for a drawn texture (data/procedural.h).
scenes:
  textures:
    - single:datasets/cornell-sample/pcd0100r.png
    - single:datasets/cornell-sample/pcd0102r.png
    - single:datasets/cornell-sample/pcd0106r.png
    - single:datasets/cornell-sample/pcd0110r.png
    - single:datasets/cornell-sample/pcd0114r.png
    - single:datasets/cornell-sample/pcd0118r.png
    - single:datasets/cornell-sample/pcd0122r.png
    - single:datasets/cornell-sample/pcd0126r.png
    - single:datasets/cornell-sample/pcd0137r.png
    - single:datasets/cornell-sample/pcd0145r.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/fruits.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/stuff.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/smarties.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/rubberwhale1.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/cards.png
    - book:/usr/share/doc/opencv-doc/examples/data/box.png
    - book:/usr/share/doc/opencv-doc/examples/data/graf1.png
    - book:/usr/share/doc/opencv-doc/examples/data/sudoku.png
    - book:/usr/share/doc/opencv-doc/examples/data/home.jpg
    - glossy:/usr/share/doc/opencv-doc/examples/data/starry_night.jpg
  leaves: 0                 # and this many drawn textures after them: leaves:0 .. leaves:<N-1>
  width_m: 1.0              # texture width on the table (height keeps the photo's aspect)
  background: 96            # grey level of the table outside the texture
  relief_m: 0               # the object box stands on the table as a box this tall, m (0: flat photo)
  min_visible: 0.6          # a view must show this fraction of the object box (else dropped)
  copies: 1                 # scenes per photo, each varied by the vary_* keys (data/vs_scene.h)
  vary_height_min: 0        # reference camera height ~ U(min, max) m (both 0: poses.reference's)
  vary_height_max: 0
  vary_width_min: 0         # photo width on the table ~ U(min, max) m (both 0: width_m)
  vary_width_max: 0
  vary_turn_deg: 0          # photo turned on the table by U(-t, t) deg
  vary_tilt_deg: 0          # reference alpha, beta + N(0, t) deg
  vary_crop: 1              # each side of the photo keeps U(c, 1), the object box inside
  vary_mirror: 0            # probability of a left-right mirror
  vary_colour_sd: 0         # per-channel gain N(1, sd)
  vary_extra_object: 0      # probability of pasting another single photo's object beside
  vary_shift: 0             # photo moved on the table by U(-s, s) m along each axis (object off-centre)
  vary_reference_visible: 1 # a varied reference view must show this fraction of the object box
  vary_relief_min: 0        # the object box's height ~ U(min, max) m (both 0: relief_m)
  vary_relief_max: 0
camera:                     # pinhole intrinsics of the rendered views (px)
  width: 640
  height: 360
  fx: 460
  fy: 460
  cx: 320
  cy: 180
poses:                      # camera poses ~ N(reference, sd) per axis; the paper's numbers
  reference: "0.288 0.344 0.532 175.8 -5.5 90.0"
  high: 1992                # views per set over all scenes (spread evenly, the rest to the first)
  mid: 1890
  low: 1680
  high_sd: "0.080 0.080 0.080 5 5 5"  # x y z (m) alpha beta gamma (deg)
  mid_sd: "0.030 0.030 0.030 2 2 2"
  low_sd: "0.010 0.010 0.005 1 1 1"
  high_orbit_deg: 0         # per set, sd of a turn about the viewed point after the sd draw (deg;
  mid_orbit_deg: 0          # 0: the paper's sets): a move and a turn that shift the view alike
  low_orbit_deg: 0
photometric:                # capture variation, seeded per view
  brightness_sd: 0.08       # global gain ~ N(1, sd)
  offset_sd: 6              # global offset, grey levels
  shadow_probability: 0.4   # a soft cast shadow across the view
  shadow_darkness: 0.35     # at most this fraction of the light removed
  noise_sd: 2.0             # sensor noise, grey levels
  specular: 140             # glossy scenes: peak of the lamp's moving highlight
# The closed loop (graspvs servo, graspvs grasp-bench): a simulated eye-in-hand camera.
robot:
  period_s: 0.03333333333333333  # control period (1/30 s): one rendered frame and one command each
  max_linear: 0.25          # saturation of the commanded twist, m/s
  max_angular_deg: 45       # deg/s
  noise_linear: 0           # actuation noise, SD per axis, m/s
  noise_angular_deg: 0      # deg/s
  latency_steps: 0          # commands take effect this many periods later
servo:
  controller: cnn           # cnn (a VS checkpoint) | pbvs (the true pose, ViSP's cdMc law)
  antisymmetric: false      # cnn: answer (f(desired, current) - f(current, desired)) / 2
  lambda_linear: 1.0        # gains on the predicted velocity
  lambda_angular: 1.0
  stop_l1: 0.05             # stop below this L1 norm of lambda * v (cm/s + deg/s), the paper's 0.05...
  stop_window: 5            # ...averaged over this many iterations
  max_iterations: 900       # 30 s at 30 Hz; then: not converged
  lost_fraction: 0.25       # the target is lost when less of its box is in view
  scene: single:datasets/cornell-sample/pcd0150r.png  # kind:path of the table photo
  desired: "0.288 0.344 0.532 175.8 -5.5 90.0"  # the desired camera pose (the scene is laid under it)
  start: "0.338 0.294 0.562 178.8 -3.5 93.0"
  photometric: true         # current frames carry the capture variation (photometric.*)
  motion: none              # none | moving: the target jumps, then slides along y, then stops
  motion_jump: "0.03 0.0"   # moving: sudden offset (m) of the target at motion_jump_s
  motion_jump_s: 1.0
  motion_speed_y: 0.02      # moving: then constant speed along y, m/s...
  motion_stop_s: 4.0        # ...until this time
grasp_bench:                # the paper's dynamic-grasping protocol (graspvs grasp-bench)
  root: datasets/cornell-sample  # targets: a Cornell-format folder, one image per object
  targets: 14
  attempts: 5               # per target: 14 x 5 = the paper's 70
  start_sd: "0.05 0.05 0.05 2 2 2"  # start pose ~ N(servo.desired, sd): m, deg
  width_m: 0.555            # the photo's width on the table: Cornell's scale in the grasp window
  max_error_mm: 10          # the VS must end this close (position)...
  max_error_deg: 3          # ...and this close (each angle) before the grasp
onpolicy:                   # on-policy VS data (graspvs vs-dataset onpolicy; DAgger, sim/onpolicy.h)
  episodes: 192             # episode e runs on the dataset's scene e mod scenes (fewer episodes than
                            # scenes: spread evenly, scene floor(e * scenes / episodes))
  max_iterations: 300       # per episode (10 s at 30 Hz); servo.* stops it sooner
  keep_every: 3             # keep every k-th visited view
  desired_views: 4          # renders of the desired pose: the episode's Low set
  desired_sd: "0.02 0.02 0.02 1.5 1.5 1.5"  # desired ~ N(the scene's reference, sd): m, deg
  start_sd: "0.06 0.06 0.04 3 3 3"  # start ~ N(desired, sd): m, deg
  min_visible: 0.6          # a visited view is kept when it shows this much of the object box
predict:                    # grasp CNN on a whole image (predict, eval's image scores, cv, grasp-bench)
  rotations: 1              # test-time augmentation: the window also seen turned by k * 360 / rotations deg...
  mirror: false             # ...and each of those mirrored; the answer is the views' mean (1, false: off)
eval:
  max_angle_deg: 30
  min_jaccard: 0.25
  overlays: 8               # overlay PNGs of test images written by eval
  latency_runs: 50          # batch-1 forward passes timed (median reported)
  max_pairs: 0              # VS: test pairs scored by eval (0: all)
  val_max_pairs: 2000       # VS: validation pairs scored after each epoch (0: all)
)yaml";
}

// The paper's VS training (Ribeiro et al. 2021, Sec. 5): these replace the grasp CNN's defaults
// above when model.name is vs1..vs4 and a config does not set the key.
const char* VsDefaultConfigYaml() {
  return R"yaml(
data:
  root: datasets/vs-quick
  split: pairs
  train_fraction: 0.80
  val_fraction: 0.15
  test_fraction: 0.05
optim:
  name: adam
  lr: 0.001
train:
  epochs: 10
  batch_size: 32
)yaml";
}

}  // namespace graspvs
