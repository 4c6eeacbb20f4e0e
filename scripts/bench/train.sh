#!/usr/bin/env bash
# graspvs training against the PyTorch peer at its best, on this machine, in one run: the grasp
# CNN (batch 144, configs/grasp_quick.yaml's crops and augmentation, graspvs's real loader) and VS
# Model 1 (batch 32, two 320x180 and two 640x360 images, configs/vs_quick.yaml on a small dataset
# rendered here first), each in float32 and in bfloat16 (train.precision; PyTorch: autocast). The
# PyTorch peer (scripts/bench/train_pytorch.py) trains the same networks on random data in memory,
# with glibc keeping freed memory (MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=1073741824), which
# makes it about 7x faster here. Every setting runs once per round, the rounds alternate, so a
# neighbour's load hits all of them; a run's rate is the median step rate after its first 4 steps
# (graspvs: batch / step seconds from metrics.jsonl, startup and validation excluded).
#
# Usage: scripts/bench/train.sh [rounds] [steps] [threads] [nproc]  (defaults: 3 rounds, 16 steps, 2, 1)
#   nproc > 1: graspvs trains as nproc processes of threads/nproc threads (`--nproc`, one global
#   batch) against PyTorch on `threads` threads: the same cores for both.
#   GRASPVS=path/to/graspvs overrides build/graspvs; WORKLOADS="grasp vs320 vs640" picks some.
# Prints one JSON object: cpu, threads, and per workload the medians (samples/s: images or image
# pairs), the per-round values, and the ratios graspvs/PyTorch in each precision and best/best.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
rounds=${1:-3}
steps=${2:-16}
threads=${3:-2}
nproc=${4:-1}
((nproc >= 1 && threads % nproc == 0)) || { echo "train.sh: threads ($threads) must be a multiple of nproc ($nproc)" >&2; exit 1; }
workloads=${WORKLOADS:-grasp vs320 vs640}
graspvs=${GRASPVS:-$root/build/graspvs}
[[ -x $graspvs ]] || { echo "train.sh: $graspvs not found (build it first)" >&2; exit 1; }
((steps > 4)) || { echo "train.sh: steps must be > 4 (the first 4 are warm-up)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=1073741824  # the peer at its best (graspvs sets its own)

if [[ $workloads == *vs* ]]; then  # 8 scenes x 48 views: plenty for 16 steps of 32 pairs
  echo "train.sh: rendering a small VS dataset" >&2
  "$graspvs" -q vs-dataset make --config "$root/configs/vs_quick.yaml" --set poses.high=128 \
    --set poses.mid=128 --set poses.low=128 --out "$tmp/vs" > /dev/null
fi

rate() { /usr/bin/python3 "$root/scripts/bench/step_rate.py" "$1"; }  # median samples/s after the first 4 steps

ours() {  # workload precision -> samples/s
  local out=$tmp/run
  rm -rf "$out"
  local args=(--set "train.max_steps=$steps" --set train.log_every=1 --set "train.precision=$2")
  case $1 in
    grasp) args+=(--config "$root/configs/grasp_quick.yaml" --set train.batch_size=144) ;;
    vs320) args+=(--config "$root/configs/vs_quick.yaml" --set "data.root=$tmp/vs") ;;
    vs640) args+=(--config "$root/configs/vs_quick.yaml" --set "data.root=$tmp/vs" --set model.width=640
                  --set model.height=360) ;;
  esac
  local world=()
  ((nproc > 1)) && world=(--nproc "$nproc")
  "$graspvs" -q --threads "$((threads / nproc))" train "${world[@]}" "${args[@]}" --out "$out" > /dev/null
  rate "$out"
}

theirs() {  # workload precision -> samples/s
  local a
  case $1 in
    grasp) a=(grasp "$threads" 144 224 224) ;;
    vs320) a=(vs1 "$threads" 32 320 180) ;;
    vs640) a=(vs1 "$threads" 32 640 360) ;;
  esac
  /usr/bin/python3 "$root/scripts/bench/train_pytorch.py" "${a[@]}" "$2" "$((steps - 4))" |
    /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["samples_per_s"])'
}

results=()
for ((i = 1; i <= rounds; i++)); do
  for w in $workloads; do
    for p in float32 bfloat16; do
      echo "train.sh: round $i/$rounds: $w $p: graspvs" >&2
      results+=("$w graspvs_$p $(ours "$w" "$p")")
      echo "train.sh: round $i/$rounds: $w $p: pytorch" >&2
      results+=("$w pytorch_$p $(theirs "$w" "$p")")
    done
  done
done

/usr/bin/python3 - "$rounds" "$threads" "$nproc" "${results[@]}" <<'PY'
import json, platform, statistics, sys
rounds, threads, nproc = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
per = {}
for line in sys.argv[4:]:
    w, k, v = line.split()
    per.setdefault(w, {}).setdefault(k, []).append(round(float(v), 1))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
out = {"cpu": cpu, "threads": threads, "graspvs_processes": nproc, "rounds": rounds, "unit": "samples/s (images; VS: image pairs)"}
for w, d in per.items():
    med = {k: statistics.median(v) for k, v in d.items()}
    best = lambda who: max(med[f"{who}_float32"], med[f"{who}_bfloat16"])
    out[w] = {"median": med, "per_round": d, "ratios": {
        "float32": round(med["graspvs_float32"] / med["pytorch_float32"], 2),
        "bfloat16": round(med["graspvs_bfloat16"] / med["pytorch_bfloat16"], 2),
        "graspvs_bfloat16/pytorch_float32": round(med["graspvs_bfloat16"] / med["pytorch_float32"], 2),
        "best/best": round(best("graspvs") / best("pytorch"), 2)}}
print(json.dumps(out))
PY
