#!/usr/bin/env bash
# The main job on the bundled Cornell sample: summarise the data, train the grasp CNN with the
# shipped recipe (configs/grasp_sample.yaml) on half its schedule, 16 epochs, and on 85 % of the
# images, image-wise and object-wise; evaluate both on the 15 % left out and print the
# accuracies. Run scripts/setup.sh first. Writes runs/quick/ (replaced on each run).
#
#   scripts/quick.sh [--threads N] [--set key=value ...]   (extra flags go to `graspvs train`)
set -euo pipefail
cd "$(dirname "$0")/.."
threads=$(nproc)
extra=()
while (($#)); do
  case $1 in
    --threads) threads=$2; shift 2 ;;
    *) extra+=("$1"); shift ;;
  esac
done
bin=build/graspvs
cfg=configs/grasp_sample.yaml
quick=(--set train.epochs=16 --set data.train_fraction=0.85 --set data.test_fraction=0.15)
out=runs/quick
rm -rf "$out"
mkdir -p "$out"

"$bin" -q dataset --out "$out/data" --stride 40
for split in iw ow; do
  echo
  echo "== training the grasp CNN, $split split ($cfg ${quick[*]}) =="
  "$bin" --threads "$threads" train --config "$cfg" --out "$out/$split" \
    "${quick[@]}" --set data.split=$split "${extra[@]}"
  "$bin" --threads "$threads" -q eval --run "$out/$split" --json >"$out/$split/eval.json"
done

/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
print("\n== grasp CNN on the Cornell sample's test split (rule: angle < 30 deg, Jaccard > 0.25) ==")
print(f"{'split':6} {'instances':>10} {'accuracy':>9} {'images':>7} {'accuracy':>9} {'ms/image':>9} {'views':>5}")
for split in ("iw", "ow"):
    e = json.load(open(f"{out}/{split}/eval.json"))
    i, m = e["instances"], e["images"]
    print(f"{split:6} {i['count']:>10} {100*i['accuracy']:>8.1f}% {m['count']:>7} {100*m['accuracy']:>8.1f}%"
          f" {e['latency_ms']:>9.2f} {e.get('test_time_views', 1):>5}")
print(f"\nruns, loss curves and overlays: {out}/iw, {out}/ow (paper, full CGD: 94.8% IW, 86.9% OW)")
PY
