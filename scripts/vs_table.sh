#!/usr/bin/env bash
# The paper's Table 6 on a CPU budget: each VS model trained for the same short schedule on one
# dataset (CONFIG, default configs/vs_quick.yaml at 320x180, EPOCHS epochs), then evaluated on
# the same test pairs: MSE, the small-displacement band, batch-1 latency, parameters.
#   scripts/vs_table.sh [EPOCHS=1] [THREADS=2] [CONFIG=configs/vs_quick.yaml]
# Runs go to runs/vs_table/<model>-e<EPOCHS> (vs_quick) or runs/vs_table/<config>-<model>-e<EPOCHS>.
set -euo pipefail
cd "$(dirname "$0")/.."
epochs=${1:-1}
threads=${2:-2}
config=${3:-configs/vs_quick.yaml}
bin=build/graspvs
stem=$(basename "$config" .yaml)
prefix=runs/vs_table/
[ "$stem" = vs_quick ] || prefix=runs/vs_table/$stem-
root=$(sed -n 's/^  root: *//p' "$config" | head -1)
[ -d "$root" ] || $bin -q vs-dataset make --config "$config"
mkdir -p runs/vs_table
for m in vs1 vs2 vs3 vs4; do
  run=$prefix$m-e$epochs
  if [ ! -f "$run/checkpoints/best.pt" ]; then
    rm -rf "$run"
    echo "== training $m ($epochs epoch(s)) -> $run" >&2
    $bin --threads "$threads" train --config "$config" --out "$run" \
      --set model.name=$m --set train.epochs="$epochs" --json > "$run.train.json"
  fi
  $bin --threads "$threads" eval --run "$run" --json > "$run.eval.json"
done
/usr/bin/python3 - "$epochs" "$prefix" "$config" <<'PY'
import json, sys
e, prefix, config = sys.argv[1:]
paper = {"vs1": (1.892, 86.77), "vs2": (1.479, 82.49), "vs3": (1.717, 70.12), "vs4": (2.585, 59.86)}
print(f"Table 6 on {config}'s dataset ({e} epoch(s), test pairs of its split); small: pairs with |label| < 1")
print(f"{'model':6} {'params':>10} {'MSE':>8} {'zero-v MSE':>11} {'small cos':>10} {'small right':>12} {'batch-1 ms':>11} {'fps':>8} | paper: {'MSE':>6} {'fps':>6}")
for m in ["vs1", "vs2", "vs3", "vs4"]:
    r = json.load(open(f"{prefix}{m}-e{e}.eval.json"))
    t = json.load(open(f"{prefix}{m}-e{e}.train.json"))
    small = r["by_label_norm"][0]
    print(f"{m:6} {r['parameters']:>10} {r['mse']:>8.3f} {r['zero_velocity_mse']:>11.3f} {small['mean_cosine']:>10.3f} "
          f"{100 * small['right_way']:>11.1f}% {r['batch1_ms']:>11.2f} {r['fps']:>8.1f} | {paper[m][0]:>13.3f} {paper[m][1]:>6.2f}"
          f"   (trained in {t['seconds']/60:.1f} min)")
PY
