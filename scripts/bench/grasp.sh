#!/usr/bin/env bash
# graspvs against its PyTorch peer on the grasp CNN, on this machine, in one run: batch-1 latency
# (graspvs's fast path; PyTorch eager channels-last and TorchScript optimize_for_inference) and
# training throughput (batch 144). The two alternate, round by round (graspvs, python, graspvs,
# python, ...), and medians over the rounds are reported, so that a neighbour's load hits both.
#
# Usage: scripts/bench/grasp.sh [threads] [rounds]       (defaults: 2 threads, 3 rounds)
#   GRASPVS=path/to/graspvs overrides build/graspvs. Environment variables reach both sides
#   (e.g. glibc's MALLOC_TRIM_THRESHOLD_/MALLOC_MMAP_THRESHOLD_, which move both eager numbers).
# Prints one JSON object: cpu, threads, rounds, the medians, the per-round values and the ratios
#   pytorch_eager_ms/graspvs_ms, pytorch_script_ms/graspvs_ms and, when `graspvs bench` reports
#   training ("train": {"grasp": {"img_per_s": F, ...}}), graspvs_img_per_s/pytorch_eager_img_per_s.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
threads=${1:-2}
rounds=${2:-3}
graspvs=${GRASPVS:-$root/build/graspvs}
[[ -x $graspvs ]] || { echo "grasp.sh: $graspvs not found (build it first)" >&2; exit 1; }

ours=()
theirs=()
for ((i = 1; i <= rounds; i++)); do
  echo "grasp.sh: round $i/$rounds: graspvs" >&2
  ours+=("$("$graspvs" --threads "$threads" bench --json)")
  echo "grasp.sh: round $i/$rounds: pytorch" >&2
  theirs+=("$(/usr/bin/python3 "$here/grasp_pytorch.py" "$threads")")
done

/usr/bin/python3 - "$threads" "$rounds" "${ours[@]}" "${theirs[@]}" <<'PY'
import json, statistics, sys

threads, rounds = int(sys.argv[1]), int(sys.argv[2])
ours = [json.loads(s) for s in sys.argv[3:3 + rounds]]
theirs = [json.loads(s) for s in sys.argv[3 + rounds:3 + 2 * rounds]]
med = statistics.median

g_ms = [o["models"]["grasp"]["batch1_ms"] for o in ours]
g_train = [o["train"]["grasp"]["img_per_s"] for o in ours
           if "grasp" in o.get("train", {}) and "img_per_s" in o["train"]["grasp"]]
p_eager = [t["eager_ms"] for t in theirs]
p_script = [t["script_ms"] for t in theirs]
p_train = [t["train"]["img_per_s"] for t in theirs]

r3 = lambda x: round(x, 3)
graspvs = {"batch1_ms": r3(med(g_ms)), "batch1_ms_rounds": [r3(x) for x in g_ms]}
if g_train:
    graspvs["train_img_per_s"] = r3(med(g_train))
    graspvs["train_img_per_s_rounds"] = [r3(x) for x in g_train]
    graspvs["train_batch"] = ours[0]["train"]["grasp"].get("batch")
pytorch = {
    "torch": theirs[0]["torch"],
    "eager_ms": r3(med(p_eager)), "eager_ms_rounds": [r3(x) for x in p_eager],
    "script_ms": r3(med(p_script)), "script_ms_rounds": [r3(x) for x in p_script],
    "train_img_per_s": r3(med(p_train)), "train_img_per_s_rounds": [r3(x) for x in p_train],
    "train_batch": theirs[0]["train"]["batch"],
}
ratios = {
    "pytorch_eager_ms/graspvs_ms": r3(pytorch["eager_ms"] / graspvs["batch1_ms"]),
    "pytorch_script_ms/graspvs_ms": r3(pytorch["script_ms"] / graspvs["batch1_ms"]),
}
if g_train:
    ratios["graspvs_img_per_s/pytorch_eager_img_per_s"] = r3(graspvs["train_img_per_s"] / pytorch["train_img_per_s"])
print(json.dumps({"cpu": ours[0].get("cpu"), "threads": threads, "rounds": rounds,
                  "graspvs": graspvs, "pytorch": pytorch, "ratios": ratios}))
PY
