# The paper's moving target: at rest, moved abruptly by 3 cm along x at t = 1 s, then sliding
# along y at 2 cm/s until t = 4 s, then stopped. The desired pose moves with it.
#   build/graspvs servo --config configs/servo_moving.yaml --vs-checkpoint runs/vs_quick --out runs/servo/moving
servo:
  antisymmetric: true       # the recipe's model runs both ways round (docs/sim.md); PBVS ignores it
  lambda_linear: 2           # the gains of every experiment here: a learned model's slowest
  lambda_angular: 2          # direction (docs/sim.md) needs them; PBVS only gets there sooner
  scene: single:datasets/cornell-sample/pcd0150r.png
  desired: "0.288 0.344 0.532 175.8 -5.5 90.0"
  start: "0.288 0.344 0.532 175.8 -5.5 90.0"
  motion: moving
  motion_jump: "0.03 0.0"
  motion_jump_s: 1.0
  motion_speed_y: 0.02
  motion_stop_s: 4.0
  max_iterations: 600
