# The paper's dynamic grasping benchmark: 14 targets x 5 attempts, start poses ~ N(reference,
# 50 mm / 2 deg per axis), servo, then grasp; a failure is the VS's or the grasp CNN's.
#   build/graspvs grasp-bench --config configs/grasp_bench.yaml --vs-checkpoint runs/vs_quick \
#       --grasp-checkpoint runs/quick/ow --out runs/grasp_bench/vs_quick
servo:
  antisymmetric: true       # the recipe's model runs both ways round (docs/sim.md); PBVS ignores it
  lambda_linear: 2           # the gains of every experiment here: a learned model's slowest
  lambda_angular: 2          # direction (docs/sim.md) needs them; PBVS only gets there sooner
  desired: "0.288 0.344 0.532 175.8 -5.5 90.0"
grasp_bench:
  root: datasets/cornell-sample
  targets: 14
  attempts: 5
