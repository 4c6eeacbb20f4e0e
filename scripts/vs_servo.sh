#!/usr/bin/env bash
# The learned-servo recipe end to end (docs/vs.md, "The closed-loop recipe"):
#   1. the VS dataset of CONFIG (192 varied scenes for configs/vs_servo.yaml)  -> RUN_DIR/dataset
#   2. round 0: Model 1 trained on it                                          -> RUN_DIR/round0
#   3. on-policy rounds r = 1..ROUNDS (DAgger): round r-1's model drives the loop over the
#      dataset's scenes (onpolicy.*), the views it visits are labelled with the exact velocity
#      to the desired pose (RUN_DIR/onpolicy<r>), and round r fine-tunes round r-1 on the
#      dataset plus every on-policy set so far (RUN_DIR/data<r>: links, RUN_DIR/round<r>).
# RUN_DIR is then a checkpoint that `graspvs servo` and `graspvs grasp-bench` accept (its
# checkpoints/ and config.yaml are the last round's). Each round's report (validation MSE by
# label size, the on-policy episodes' outcome) goes to RUN_DIR/rounds.json.
#
#   scripts/vs_servo.sh RUN_DIR [CONFIG]        (CONFIG: configs/vs_servo.yaml)
# Environment: ROUNDS (3: the rounds behind docs/sim.md's benchmark; 104 min on 2 cores),
# ROUND_EPOCHS (1: epochs of each fine-tuning), ROUND_LR (0.0005,
# cosine), THREADS (2: threads of each training; the dataset and on-policy steps run THREADS processes of
# one thread, which is faster for them), CHECKPOINT_EVERY (1000: steps between a training's checkpoints, so that a
# killed round resumes mid-epoch), GRASPVS (the build/graspvs beside this script), SETS (config
# overrides for the dataset, every training and every on-policy step, "key=value ...", applied
# before the script's own; e.g. "scenes.vary_relief_max=0.08" for scenes with relief).
# Disk: configs/vs_servo.yaml's run writes about 26 GB (the dataset 2.7, each on-policy step up to
# 8.0); an on-policy step refuses to start, with one message, on a disk with less free than it may write.
# Resumable: a step whose result exists is skipped, a killed training resumes from its last
# checkpoint, a killed dataset or on-policy step starts over (they write through DIR.partial).
set -euo pipefail
run=${1:?usage: scripts/vs_servo.sh RUN_DIR [CONFIG]}
cfg=${2:-configs/vs_servo.yaml}
bin=${GRASPVS:-$(dirname "$0")/../build/graspvs}
rounds=${ROUNDS:-3}
round_epochs=${ROUND_EPOCHS:-1}
round_lr=${ROUND_LR:-0.0005}
threads=${THREADS:-2}
checkpoint_every=${CHECKPOINT_EVERY:-1000}
[ -f "$cfg" ] || { echo "vs_servo.sh: config $cfg not found" >&2; exit 1; }
[ -x "$bin" ] || { echo "vs_servo.sh: $bin not found: build first (scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$run"
t0=$(date +%s)
steps=$((2 + 2 * rounds))
done_steps=0
say() {
  local el=$(( $(date +%s) - t0 ))
  echo "[vs_servo $(date +%T)] step $((done_steps + 1))/$steps: $* (elapsed $((el / 60)) min)" >&2
}
g() { "$bin" --threads "$threads" "$@"; }
sets=()
for kv in ${SETS:-}; do sets+=(--set "$kv"); done

# A training round: resume a killed one, skip a finished one (RUN/result.json marks it).
train_round() {
  local dir=$1
  shift
  if [ -f "$dir/result.json" ]; then return; fi
  # The output goes beside the folder (a first start has no folder yet), one name either way, so
  # a killed start's file is overwritten by the resume's.
  if [ -f "$dir/checkpoints/last.pt" ]; then
    g train --resume "$dir" --json > "$dir.result.tmp"
  else
    g train --config "$cfg" --out "$dir" "${sets[@]}" --set "train.checkpoint_every=$checkpoint_every" "$@" --json > "$dir.result.tmp"
  fi
  mv "$dir.result.tmp" "$dir/result.json"
}

# The validation MSE of a round's model by label size (eval on its own test pairs).
eval_round() {
  local dir=$1
  [ -f "$dir/eval/vs_eval.json" ] || g -q eval --run "$dir" --json > /dev/null
}

say "dataset ($cfg)"
# Rendering is single-threaded per process: one process per thread.
[ -f "$run/dataset/summary.json" ] ||
  "$bin" --threads 1 vs-dataset make --nproc "$threads" --config "$cfg" "${sets[@]}" --out "$run/dataset" --json > /dev/null
done_steps=$((done_steps + 1))

say "round 0: training"
train_round "$run/round0" --set "data.root=$run/dataset"
eval_round "$run/round0"
done_steps=$((done_steps + 1))

for r in $(seq 1 "$rounds"); do
  prev=$run/round$((r - 1))
  say "round $r: on-policy episodes with $prev"
  [ -f "$run/onpolicy$r/summary.json" ] ||
    "$bin" --threads 1 vs-dataset onpolicy --nproc "$threads" --config "$cfg" "${sets[@]}" --set "seed=$r" --vs-checkpoint "$prev" --from "$run/dataset" \
      --out "$run/onpolicy$r" --json > /dev/null
  done_steps=$((done_steps + 1))

  say "round $r: fine-tuning $prev on the dataset and on-policy sets 1..$r"
  data=$run/data$r
  if [ ! -f "$run/round$r/result.json" ] && [ ! -f "$run/round$r/checkpoints/last.pt" ]; then
    rm -rf "$data"
    mkdir -p "$data"
    for src in "$run/dataset" $(for k in $(seq 1 "$r"); do echo "$run/onpolicy$k"; done); do
      for scene in "$src"/*/; do ln -s "$(readlink -f "$scene")" "$data/$(basename "$scene")"; done
    done
  fi
  train_round "$run/round$r" --set "data.root=$data" --set "train.init=$prev" --set "train.epochs=$round_epochs" \
    --set "optim.lr=$round_lr" --set optim.lr_schedule=cosine
  eval_round "$run/round$r"
  done_steps=$((done_steps + 1))
done

last=$run/round$rounds
ln -sfn "round$rounds/checkpoints" "$run/checkpoints"
cp "$last/config.yaml" "$run/config.yaml"
/usr/bin/python3 - "$run" "$rounds" <<'PY'
import json, os, sys
run, rounds = sys.argv[1], int(sys.argv[2])
out = []
for r in range(rounds + 1):
    e = json.load(open(f"{run}/round{r}/eval/vs_eval.json"))
    row = {"round": r, "test_mse": e.get("mse"), "by_label_norm": e.get("by_label_norm")}
    op = f"{run}/onpolicy{r + 1}/summary.json"  # the episodes this round's model drove
    if os.path.exists(op):
        s = json.load(open(op))
        row["onpolicy"] = {k: s[k] for k in ("episodes", "converged", "lost", "median_final_mm", "median_final_deg", "pairs")}
    out.append(row)
json.dump(out, open(f"{run}/rounds.json", "w"), indent=2)
for row in out:
    small = next((b for b in row["by_label_norm"] or [] if b["label_norm"].startswith("below")), None)
    print(f"round {row['round']}: test MSE {row['test_mse']:.3f}", end="")
    if small: print(f", below-1 band MSE {small['mse']:.3f} (cosine {small['mean_cosine']:.3f})", end="")
    if "onpolicy" in row:
        o = row["onpolicy"]
        print(f"; its episodes: {o['converged']}/{o['episodes']} converged, {o['lost']} lost, median final {o['median_final_mm']:.1f} mm {o['median_final_deg']:.2f} deg", end="")
    print()
PY
echo "[vs_servo] done in $(( ($(date +%s) - t0) / 60 )) min: $run is the model (servo/grasp-bench --vs-checkpoint $run)" >&2
