# The 70-attempt benchmark with a stop rule a learned controller can meet: grasp once the
# command has settled, its L1 norm averaged over 1 s (30 frames) below 0.2 cm/s + deg/s. The
# paper's 0.05 over 5 frames (configs/grasp_bench.yaml) sits below the output floor of the
# models trained here (0.1-0.2 near the goal, docs/sim.md), so under it every learned attempt
# runs out of iterations. The pose gate before the grasp is unchanged (10 mm, 3 deg).
#   build/graspvs grasp-bench --config configs/grasp_bench_settled.yaml --vs-checkpoint runs/vs_servo \
#       --grasp-checkpoint runs/grasp_sample --out runs/grasp_bench/settled
servo:
  antisymmetric: true       # the recipe's model runs both ways round (docs/sim.md); PBVS ignores it
  lambda_linear: 2
  lambda_angular: 2
  desired: "0.288 0.344 0.532 175.8 -5.5 90.0"
  stop_l1: 0.2
  stop_window: 30
grasp_bench:
  root: datasets/cornell-sample
  targets: 14
  attempts: 5
