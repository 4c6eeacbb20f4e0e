# The paper's grasp CNN training, image-wise split (Ribeiro et al. 2021, Sec. 3.1): MSE, Nadam
# lr 0.002, batch 144, 30 epochs, the full 335x sliding-crop augmentation (stride 10.2 px).
# Needs the full Cornell dataset at datasets/cornell (datasets/README.md); on 2 CPU cores it
# takes days (about 250k instances per epoch).
data:
  root: datasets/cornell
  split: iw
