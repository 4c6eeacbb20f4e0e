# Unseen scenes for the recipe's models (the paper's Table 6 on a by-scene test split): 22 photos
# that no training set here uses (configs/vs_servo.yaml's are Cornell objects 14-22 and 16 other
# opencv-doc photos): for each Cornell object 0-13 the image after the grasp benchmark's target
# (for object 13 the one after Table 8's pcd0150) and 8 opencv-doc photos, varied as the
# recipe's scenes are (2 copies each: 44 scenes) and posed with its three sets. No model trains on
# this dataset: data.split scenes keeps 1 scene as a nominal training share (the split needs one)
# and tests on the other 43 (18,060 pairs). A run of another model: add --set model.name=vs2 (eval
# checks the checkpoint against the config).
#   build/graspvs vs-dataset make --config configs/vs_servo_test.yaml              # -> datasets/vs-servo-test
#   build/graspvs eval --config configs/vs_servo_test.yaml --checkpoint runs/vs_servo --out runs/vs_servo/eval_scenes
seed: 0
data:
  root: datasets/vs-servo-test
  split: scenes
  train_fraction: 0.03
  val_fraction: 0
  test_fraction: 0.97
scenes:
  textures:
    - single:datasets/cornell-sample/pcd0101r.png
    - single:datasets/cornell-sample/pcd0103r.png
    - single:datasets/cornell-sample/pcd0107r.png
    - single:datasets/cornell-sample/pcd0111r.png
    - single:datasets/cornell-sample/pcd0115r.png
    - single:datasets/cornell-sample/pcd0119r.png
    - single:datasets/cornell-sample/pcd0123r.png
    - single:datasets/cornell-sample/pcd0127r.png
    - single:datasets/cornell-sample/pcd0130r.png
    - single:datasets/cornell-sample/pcd0134r.png
    - single:datasets/cornell-sample/pcd0138r.png
    - single:datasets/cornell-sample/pcd0142r.png
    - single:datasets/cornell-sample/pcd0146r.png
    - single:datasets/cornell-sample/pcd0151r.png
    - multiple:/usr/share/doc/opencv-doc/examples/data/apple.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/orange.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/messi5.jpg
    - multiple:/usr/share/doc/opencv-doc/examples/data/HappyFish.jpg
    - book:/usr/share/doc/opencv-doc/examples/data/graf3.png
    - book:/usr/share/doc/opencv-doc/examples/data/leuvenB.jpg
    - book:/usr/share/doc/opencv-doc/examples/data/aero1.jpg
    - glossy:/usr/share/doc/opencv-doc/examples/data/chicky_512.png
  copies: 2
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
  high: 528                 # 12 per scene and set, as configs/vs_servo.yaml
  mid: 528
  low: 528
  high_sd: "0.080 0.080 0.060 5 5 5"
  mid_sd: "0.020 0.020 0.015 1.5 1.5 1.5"
  low_sd: "0.004 0.004 0.003 0.3 0.3 0.3"
model:
  name: vs1
  width: 320
  height: 180
