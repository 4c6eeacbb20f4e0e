#!/usr/bin/env bash
# One closed-loop experiment over many scenes: does a VS model servo on photos it never saw?
#   scripts/servo_scenes.sh RUN CONFIG IMAGE...    (RUN: a VS run, or "pbvs")
# Each IMAGE (a Cornell-format photo) becomes the scene (servo.scene=single:IMAGE) of CONFIG's
# set-up (configs/servo_{table8,dynamic,moving}.yaml); results in runs/servo_scenes/<config>-<run>/.
# Prints one line per image and the count that met the stop rule, the median final errors.
# Environment: SETS (config overrides for every run, "key=value ...", e.g. "scenes.relief_m=0.06"
# for scenes with relief), TAG (appended to the results folder's name), THREADS (2), GRASPVS.
set -euo pipefail
cd "$(dirname "$0")/.."
run=${1:?usage: scripts/servo_scenes.sh RUN CONFIG IMAGE...}
cfg=${2:?usage: scripts/servo_scenes.sh RUN CONFIG IMAGE...}
shift 2
[ $# -gt 0 ] || { echo "servo_scenes.sh: no image given" >&2; exit 1; }
bin=${GRASPVS:-build/graspvs}
if [ "$run" = pbvs ]; then ctl=(--controller pbvs); else ctl=(--vs-checkpoint "$run"); fi
sets=()
for kv in ${SETS:-}; do sets+=(--set "$kv"); done
out=runs/servo_scenes/$(basename "$cfg" .yaml)-$(basename "$run")${TAG:+-$TAG}
mkdir -p "$out"
for img in "$@"; do
  [ -f "$img" ] || { echo "servo_scenes.sh: $img not found" >&2; exit 1; }
  name=$(basename "$img" .png)
  "$bin" -q --threads "${THREADS:-2}" servo --config "$cfg" "${ctl[@]}" "${sets[@]}" --set "servo.scene=single:$img" \
    --out "$out/$name" --json > "$out/$name.json"
done
/usr/bin/python3 - "$out" "$@" <<'PY'
import json, os, statistics, sys
out, images = sys.argv[1], sys.argv[2:]
rows = []
print(f"{'image':12} {'stop':15} {'iter':>5} {'mm':>7} {'deg':>6} {'px':>6} {'Hz':>6}")
for img in images:
    j = json.load(open(os.path.join(out, os.path.basename(img)[:-4] + ".json")))
    e = j["final_error"]
    mm = (e["x_mm"] ** 2 + e["y_mm"] ** 2 + e["z_mm"] ** 2) ** 0.5
    deg = max(abs(e["alpha_deg"]), abs(e["beta_deg"]), abs(e["gamma_deg"]))
    rows.append((j["converged"], mm, deg, j["final_image_error_px"]))
    print(f"{os.path.basename(img)[:-4]:12} {j['stop_reason']:15} {j['iterations']:>5} {mm:>7.2f} {deg:>6.2f} "
          f"{j['final_image_error_px']:>6.2f} {j['loop_hz']:>6.1f}")
print(f"met the stop rule: {sum(r[0] for r in rows)} / {len(rows)}; median final error "
      f"{statistics.median(r[1] for r in rows):.2f} mm, {statistics.median(r[2] for r in rows):.3f} deg (largest angle), "
      f"{statistics.median(r[3] for r in rows):.2f} px")
PY
