#!/usr/bin/env bash
# The paper's 70-attempt dynamic-grasping benchmark (configs/grasp_bench.yaml) for PBVS and each
# given VS run, with one grasp CNN: successes, grasp and VS failures, final errors, time.
#   scripts/grasp_bench_table.sh [--config FILE] GRASP_RUN [VS_RUN ...]
#   (e.g. runs/grasp_sample runs/vs_servo; FILE defaults to configs/grasp_bench.yaml, and the
#   runs go to runs/<FILE's name>/<controller>)
# The configs run a VS model antisymmetric (docs/sim.md); a VS_RUN written RUN:plain runs it
# one way round (servo.antisymmetric=false), named <run>-plain.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/graspvs
config=configs/grasp_bench.yaml
if [ "${1:-}" = --config ]; then config=$2; shift 2; fi
[ $# -ge 1 ] || { echo "usage: scripts/grasp_bench_table.sh [--config FILE] GRASP_RUN [VS_RUN ...]" >&2; exit 2; }
grasp=$1
shift
out=runs/$(basename "$config" .yaml)
mkdir -p "$out"
names=(pbvs)
$bin -q --threads 2 grasp-bench --config "$config" --controller pbvs --grasp-checkpoint "$grasp" \
  --out "$out/pbvs" --json > "$out/pbvs.json"
for spec in "$@"; do
  run=${spec%:plain}
  name=$(basename "$run")
  extra=()
  if [ "$spec" != "$run" ]; then name=$name-plain; extra=(--set servo.antisymmetric=false); fi
  names+=("$name")
  $bin -q --threads 2 grasp-bench --config "$config" --vs-checkpoint "$run" "${extra[@]}" \
    --grasp-checkpoint "$grasp" --out "$out/$name" --json > "$out/$name.json"
done
/usr/bin/python3 - "$out" "${names[@]}" <<'PY'
import json, sys
out = sys.argv[1]
print(f"{out}:")
print(f"{'controller':16} {'successes':>10} {'rate':>7} {'grasp fail':>11} {'VS fail':>8} {'met stop':>9} {'median mm':>10} {'median px':>10}")
for n in sys.argv[2:]:
    j = json.load(open(f"{out}/{n}.json"))
    f = j["final"]  # grasp-bench's own medians over every attempt
    print(f"{n:16} {j['successes']:>7}/{j['attempts']:<2} {100 * j['success_rate']:>6.1f}% {j['failures']['grasp']:>11} "
          f"{j['failures']['vs']:>8} {f['met_stop_rule']:>9} {f['median_mm']:>10.1f} {f['median_px']:>10.2f}")
print("paper (Kinova Gen3, Model 1): 60/70 (85.7 %), 6 grasp and 4 VS failures")
PY
