#!/usr/bin/env bash
# The paper's closed-loop experiments for PBVS and each given VS run: Table 8's set-up, the
# dynamic-grasp start and the moving target; final errors, iterations, loop rate.
#   scripts/servo_table.sh [RUN ...]     (default: runs/vs_quick)
# The configs run a VS model antisymmetric (docs/sim.md); a RUN written RUN:plain runs it one
# way round (servo.antisymmetric=false), named <run>-plain.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/graspvs
runs=("$@")
[ ${#runs[@]} -gt 0 ] || runs=(runs/vs_quick)
mkdir -p runs/servo
for exp in table8 dynamic moving; do
  $bin -q --threads 2 servo --config configs/servo_$exp.yaml --controller pbvs --out runs/servo/$exp-pbvs --json \
    > runs/servo/$exp-pbvs.json
  for spec in "${runs[@]}"; do
    run=${spec%:plain}
    name=$(basename "$run")
    extra=()
    if [ "$spec" != "$run" ]; then name=$name-plain; extra=(--set servo.antisymmetric=false); fi
    $bin -q --threads 2 servo --config configs/servo_$exp.yaml --vs-checkpoint "$run" "${extra[@]}" \
      --out runs/servo/$exp-$name --json > runs/servo/$exp-$name.json
  done
done
/usr/bin/python3 - "${runs[@]}" <<'PY'
import json, os, sys
names = ["pbvs"] + [os.path.basename(r[:-6]) + "-plain" if r.endswith(":plain") else os.path.basename(r) for r in sys.argv[1:]]
print(f"{'experiment':9} {'controller':14} {'stop':15} {'iter':>5} {'x mm':>8} {'y mm':>8} {'z mm':>8} {'a deg':>7} {'b deg':>7} {'g deg':>7} {'px':>7} {'Hz':>6}")
for exp in ["table8", "dynamic", "moving"]:
    for n in names:
        j = json.load(open(f"runs/servo/{exp}-{n}.json"))
        e = j["final_error"]
        print(f"{exp:9} {n:14} {j['stop_reason']:15} {j['iterations']:>5} {e['x_mm']:>8.2f} {e['y_mm']:>8.2f} {e['z_mm']:>8.2f} "
              f"{e['alpha_deg']:>7.3f} {e['beta_deg']:>7.3f} {e['gamma_deg']:>7.3f} {j['final_image_error_px']:>7.2f} {j['loop_hz']:>6.1f}")
print("px: final image error, the object box's corners and centre, current against desired view (docs/sim.md)")
print("paper (Model 1 on the Kinova Gen3, Table 8): within 1.3 / 2.3 / 4.0 mm and 0.56 / 0.29 / 0.57 deg")
PY
