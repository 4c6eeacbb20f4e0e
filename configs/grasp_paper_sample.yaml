# The paper's grasp recipe (Ribeiro et al. 2021, Sec. 3.1) on the bundled 85-image sample, as it
# is: MSE against one positive drawn per crop, the 5-output angle, no augmentation beyond the
# 335x sliding crops (stride 10.2 px), Nadam lr 0.002, batch 144, 30 epochs (every other key is
# the default, which is the paper's). Object-wise split with a 5 % validation carve-out for
# checkpoints/best.pt and no test split: cross-validate it with `graspvs cv`. About 28,700
# instances per epoch: roughly an hour and a half of training on 2 cores.
data:
  split: ow
  train_fraction: 0.95
  val_fraction: 0.05
  test_fraction: 0.0
