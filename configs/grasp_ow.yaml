# The paper's grasp CNN training, object-wise split: no object of the test split is trained on.
# Same settings as grasp_iw.yaml.
data:
  root: datasets/cornell
  split: ow
