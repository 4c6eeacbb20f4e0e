# A CPU-sized run on the bundled 85-image Cornell sample: about 5 minutes on 2 cores, so that
# scripts/quick.sh trains it image-wise and object-wise in about 10. The paper's model, loss and
# optimiser; a coarser offset grid (about 26 crops per image instead of 336) and a smaller batch,
# so that the run sees every training image many times in few steps.
data:
  root: datasets/cornell-sample
  split: iw
  train_fraction: 0.80      # 5% validation (4 images) instead of the paper's 1% (1 image), so
  val_fraction: 0.05        # that checkpoints/best.pt is picked on more than one picture
crop:
  stride: 40
train:
  epochs: 8
  batch_size: 32
