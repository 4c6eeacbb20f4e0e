#!/usr/bin/env bash
# The exported models against graspvs, on this machine, in one run: each checkpoint is exported in
# the three formats (graspvs export), then, round by round, graspvs's own batch-1 latency (graspvs
# bench, one view) alternates with the same network's in the Python twin, in TorchScript through
# torch.jit.load and in OpenCV DNN on the ONNX file (export_runtimes.py). Medians over the rounds.
#
# Usage: scripts/bench/export.sh GRASP_RUN VS_RUN [threads] [rounds] [runs]   (2, 3, 100)
#   GRASP_RUN, VS_RUN: checkpoints or run folders (a grasp network's: grasp_cnn or grasp_fcn; a VS model's)
# Prints one JSON object: threads, cpu, per model the file sizes (checkpoint and exports), the
# medians (graspvs_ms, twin_ms, torchscript_ms, opencv_dnn_ms), their ratios to graspvs_ms, the
# largest output differences, and the per-round values.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
grasp=${1:?usage: export.sh GRASP_RUN VS_RUN [threads] [rounds] [runs]}
vs=${2:?usage: export.sh GRASP_RUN VS_RUN [threads] [rounds] [runs]}
threads=${3:-2}
rounds=${4:-3}
runs=${5:-100}
graspvs=${GRASPVS:-$root/build/graspvs}
[[ -x $graspvs ]] || { echo "export.sh: $graspvs not found (build it first)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

bases=()
for ckpt in "$grasp" "$vs"; do
  model=$("$graspvs" -q export --checkpoint "$ckpt" --format weights --out "$tmp/probe.pt" --json |
    /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["model"])')
  for f in weights torchscript; do
    "$graspvs" -q export --checkpoint "$ckpt" --format $f --out "$tmp/$model.$f.pt" > /dev/null
  done
  "$graspvs" -q export --checkpoint "$ckpt" --format onnx --out "$tmp/$model.onnx" > /dev/null
  bases+=("$tmp/$model")
done
vs_model=$(basename "${bases[1]}")

ours=()
theirs=()
for ((i = 1; i <= rounds; i++)); do
  echo "export.sh: round $i/$rounds: graspvs" >&2
  ours+=("$("$graspvs" -q --threads "$threads" bench --checkpoint "$grasp" --one-view --vs-checkpoint "$vs" \
    --models "grasp,$vs_model" --runs "$runs" --train-steps 0 --json)")
  echo "export.sh: round $i/$rounds: python twin, torchscript, opencv dnn" >&2
  # PyTorch at its best: glibc keeps freed memory (else every call maps and faults its activations
  # in again, several times slower); set these yourself to measure it otherwise.
  theirs+=("$(MALLOC_MMAP_MAX_=${MALLOC_MMAP_MAX_:-0} MALLOC_TRIM_THRESHOLD_=${MALLOC_TRIM_THRESHOLD_:-1073741824} \
    /usr/bin/python3 "$here/export_runtimes.py" "$threads" "$runs" "${bases[@]}")")
done

/usr/bin/python3 - "$rounds" "$grasp" "$vs" "${ours[@]}" "${theirs[@]}" <<'PY'
import json, os, statistics, sys
rounds, grasp, vs = int(sys.argv[1]), sys.argv[2], sys.argv[3]
ours = [json.loads(s) for s in sys.argv[4:4 + rounds]]
theirs = [json.loads(s) for s in sys.argv[4 + rounds:4 + 2 * rounds]]
med = statistics.median

def checkpoint_bytes(p):
    if os.path.isdir(p):
        p = os.path.join(p, "checkpoints", "best.pt")
    return os.path.getsize(os.path.realpath(p))

out = {"threads": ours[0]["threads"], "cpu": ours[0]["cpu"], "rounds": rounds, "models": {}}
for model, ckpt in zip(theirs[0]["models"], (grasp, vs)):
    key = "grasp" if model.startswith("grasp_") else model  # bench names the grasp network "grasp"
    g = [o["models"][key]["batch1_ms"] for o in ours]
    row = {"checkpoint_bytes": checkpoint_bytes(ckpt), "bytes": theirs[0]["models"][model]["bytes"],
           "input": theirs[0]["models"][model]["input"], "graspvs_ms": round(med(g), 4), "per_round": {"graspvs_ms": g}}
    for k in ("twin_ms", "torchscript_ms", "opencv_dnn_ms"):
        v = [t["models"][model][k] for t in theirs]
        row[k] = round(med(v), 4)
        row[k.replace("_ms", "_over_graspvs")] = round(med(v) / med(g), 2)
        row["per_round"][k] = v
    for k in ("torchscript_diff", "opencv_dnn_diff"):
        row[k] = max(t["models"][model][k] for t in theirs)
    out["models"][model] = row
print(json.dumps(out))
PY
