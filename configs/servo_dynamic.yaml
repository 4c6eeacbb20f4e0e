# The paper's dynamic-grasp start: displaced by [0.15, -0.15, 0.05 m, 5, -5, 5 deg] from the
# reference pose, over an unseen object.
#   build/graspvs servo --config configs/servo_dynamic.yaml --vs-checkpoint runs/vs_quick --out runs/servo/dynamic
servo:
  antisymmetric: true       # the recipe's model runs both ways round (docs/sim.md); PBVS ignores it
  lambda_linear: 2           # the gains of every experiment here: a learned model's slowest
  lambda_angular: 2          # direction (docs/sim.md) needs them; PBVS only gets there sooner
  scene: single:datasets/cornell-sample/pcd0150r.png
  desired: "0.288 0.344 0.532 175.8 -5.5 90.0"
  start: "0.438 0.194 0.582 180.8 -10.5 95.0"
