#!/usr/bin/env bash
# The grasp recipe's ablation by cross-validation (docs/training.md): each row is one
# `graspvs cv` of a config plus overrides, on the same folds (the first row's folds.json), and
# the table gives whole-image accuracy, its 95 % Wilson interval and training minutes per fold.
# A row whose folder holds a finished cv is read, a killed one resumes, so the script can be
# re-run until done.
#
#   scripts/grasp_cv_table.sh [--threads N] [--split ow|iw] [--folds K] [--out DIR] ROW...
#   ROW = name=CONFIG[,key=value,...]   e.g. base=configs/grasp_quick.yaml
#                                            aug=configs/grasp_quick.yaml,augment.rotation_deg=180
set -euo pipefail
cd "$(dirname "$0")/.."
threads=$(nproc) split=ow folds=5 out=runs/cv
rows=()
while (($#)); do
  case $1 in
    --threads) threads=$2; shift 2 ;;
    --split) split=$2; shift 2 ;;
    --folds) folds=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) rows+=("$1"); shift ;;
  esac
done
((${#rows[@]})) || { echo "usage: $0 [--threads N] [--split ow|iw] [--folds K] [--out DIR] name=CONFIG[,key=value...] ..." >&2; exit 2; }
bin=${GRASPVS_BIN:-build/graspvs}  # GRASPVS_BIN: a copy, so that a rebuild does not change a long table midway
mkdir -p "$out"
folds_file=""
for row in "${rows[@]}"; do
  name=${row%%=*} spec=${row#*=}
  IFS=, read -r -a parts <<<"$spec"
  config=${parts[0]}
  sets=()
  for kv in "${parts[@]:1}"; do sets+=(--set "$kv"); done
  dir=$out/$split-$name
  if [[ -f $dir/cv.json ]]; then
    :
  elif [[ -f $dir/folds.json ]]; then
    echo "== $name: resuming $dir" >&2
    "$bin" --threads "$threads" cv --resume "$dir" --json >/dev/null
  else
    echo "== $name: $bin cv --config $config ${sets[*]} --split $split --folds $folds" >&2
    "$bin" --threads "$threads" cv --config "$config" "${sets[@]}" --split "$split" --folds "$folds" \
      ${folds_file:+--folds-file "$folds_file"} --out "$dir" --json >/dev/null
  fi
  [[ -n $folds_file ]] || folds_file=$dir/folds.json
done

/usr/bin/python3 - "$out" "$split" "${rows[@]}" <<'PY'
import json, sys
out, split, rows = sys.argv[1], sys.argv[2], sys.argv[3:]
print(f"| {split} variant | accuracy | 95 % CI | min / fold | overrides |")
print("|---|---|---|---|---|")
for row in rows:
    name, spec = row.split("=", 1)
    r = json.load(open(f"{out}/{split}-{name}/cv.json"))
    lo, hi = r["ci95"]
    minutes = r["train_seconds"] / 60 / r["folds"]
    parts = spec.split(",")
    print(f"| {name} | {r['correct']}/{r['images']} = {100*r['accuracy']:.1f} % | {100*lo:.1f}-{100*hi:.1f} % "
          f"| {minutes:.1f} | `{parts[0]}` {' '.join(parts[1:])} |")
PY
