# The paper's Table 8 set-up: servo from the start pose to the reference over an object the VS
# model never saw in training (pcd0150, a box of oats: not among configs/vs_quick.yaml's scenes).
#   build/graspvs servo --config configs/servo_table8.yaml --vs-checkpoint runs/vs_quick --out runs/servo/table8
#   build/graspvs servo --config configs/servo_table8.yaml --controller pbvs --out runs/servo/table8_pbvs
servo:
  antisymmetric: true       # the recipe's model runs both ways round (docs/sim.md); PBVS ignores it
  lambda_linear: 2           # the gains of every experiment here: a learned model's slowest
  lambda_angular: 2          # direction (docs/sim.md) needs them; PBVS only gets there sooner
  scene: single:datasets/cornell-sample/pcd0150r.png
  desired: "0.276 0.390 0.411 177.734 -4.326 90.252"
  start: "0.344 0.326 0.372 -179.089 -3.201 91.907"
