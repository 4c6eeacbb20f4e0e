# graspvs VS scene: a photo on the table (z = 0), seen by a pinhole camera
texture: texture.png
kind: single
width_m: 1
background: 96
object_box: [251, 258.048, 70, 91.951999999999998]
camera:
  width: 640
  height: 360
  fx: 460
  fy: 460
  cx: 320
  cy: 180
reference: [0.28799999999999998, 0.34399999999999997, 0.53200000000000003, 175.80000000000001, -5.5, 90]
sets:
  high: [0, 1]
  mid: [2, 2]
  low: [3, 3]
seed: 0
