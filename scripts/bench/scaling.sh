#!/usr/bin/env bash
# Data-parallel scaling of `graspvs train` on this machine, its real loader included: the grasp CNN
# (configs/grasp_quick.yaml's data and crops, batch 144 unless overridden) as 1 process x 1 thread,
# 1 x 2 and 2 processes x 1 thread (`--nproc 2`, one global batch), and the PyTorch peer at its
# best (scripts/bench/grasp_pytorch.py: 2 threads, random data in memory, glibc keeping freed
# memory), in alternating rounds so that a neighbour's load hits all four. Throughput is the median over a run's steps after the first
# `warmup` (global batch / step seconds from metrics.jsonl: startup and validation excluded).
#
# Usage: scripts/bench/scaling.sh [rounds] [steps] [extra --set ...]   (defaults: 3 rounds, 24 steps)
#   e.g. scripts/bench/scaling.sh 3 24 --set train.batch_size=32
# Prints one JSON object: cpu, per-setting medians and per-round values (img/s), and the ratios
# 2x1 / 1x1 (the issue's scaling figure), 2x1 / 1x2 and each graspvs setting / PyTorch's.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
rounds=${1:-3}
steps=${2:-24}
shift 2 || shift $#
graspvs=${GRASPVS:-$root/build/graspvs}
[[ -x $graspvs ]] || { echo "scaling.sh: $graspvs not found (build it first)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
common=(train --config "$root/configs/grasp_quick.yaml" --set train.batch_size=144 --set "train.max_steps=$steps"
        --set train.log_every=1 "$@")

rate() { /usr/bin/python3 "$root/scripts/bench/step_rate.py" "$1"; }  # median img/s after the first 4 steps

declare -A runs=([1x1]="--threads 1" [1x2]="--threads 2" [2x1]="--threads 1 --nproc 2")
results=()
for ((i = 1; i <= rounds; i++)); do
  echo "scaling.sh: round $i/$rounds: pytorch" >&2
  py=$(MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=1073741824 /usr/bin/python3 "$root/scripts/bench/grasp_pytorch.py" 2 100 "$steps")
  results+=("pytorch=$(/usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])["train"]["img_per_s"])' "$py")")
  for k in 1x1 1x2 2x1; do
    echo "scaling.sh: round $i/$rounds: $k" >&2
    read -r -a flags <<< "${runs[$k]}"
    out=$tmp/$k-$i
    threads=(${flags[0]} ${flags[1]})
    "$graspvs" -q "${threads[@]}" "${common[@]}" "${flags[@]:2}" --out "$out" > /dev/null
    results+=("$k=$(rate "$out")")
  done
done

/usr/bin/python3 - "$rounds" "${results[@]}" <<'PY'
import json, platform, statistics, sys
rounds = int(sys.argv[1])
per = {}
for kv in sys.argv[2:]:
    k, v = kv.split("=")
    per.setdefault(k, []).append(round(float(v), 1))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
med = {k: statistics.median(v) for k, v in per.items()}
print(json.dumps({"cpu": cpu, "rounds": rounds, "img_per_s": med, "per_round": per,
                  "ratio_2x1_over_1x1": round(med["2x1"] / med["1x1"], 2),
                  "ratio_2x1_over_1x2": round(med["2x1"] / med["1x2"], 2),
                  "over_pytorch": {k: round(med[k] / med["pytorch"], 2) for k in ("1x1", "1x2", "2x1")}}))
PY
