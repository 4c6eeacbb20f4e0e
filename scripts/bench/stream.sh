#!/usr/bin/env bash
# The stream modes' end-to-end frame rate on 640x480 input: `predict --video` and `servo-stream`
# over the Cornell sample read as an image sequence (85 frames, PNG decoding included), with and
# without writing the overlay video. Each case runs ROUNDS times; the medians are reported.
#
#   scripts/bench/stream.sh GRASP_RUN [VS_RUN] [THREADS] [ROUNDS]      (2 threads, 5 rounds)
# GRASPVS=path/to/graspvs overrides build/graspvs. Prints one JSON object.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
grasp=${1:?usage: scripts/bench/stream.sh GRASP_RUN [VS_RUN] [THREADS] [ROUNDS]}
vs=${2:-}
threads=${3:-2}
rounds=${4:-5}
bin=${GRASPVS:-$root/build/graspvs}
[[ -x $bin ]] || { echo "stream.sh: $bin not found (build it first)" >&2; exit 1; }
frames="$root/datasets/cornell-sample/pcd0100r.png"  # the sequence pcd0100r.png .. pcd0184r.png
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The summary line's fps of one run.
fps() { "$bin" --threads "$threads" -q "$@" | tail -1 | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["summary"]["fps"])'; }
declare -A runs
for ((i = 1; i <= rounds; i++)); do
  echo "stream.sh: round $i/$rounds" >&2
  runs[predict]+=" $(fps predict --checkpoint "$grasp" --video "$frames")"
  runs[predict_overlay]+=" $(fps predict --checkpoint "$grasp" --video "$frames" --out "$tmp/o.avi")"
  if [[ -n $vs ]]; then
    runs[servo_stream]+=" $(fps servo-stream --vs-checkpoint "$vs" --desired "$root/datasets/cornell-sample/pcd0100r.png" --video "$frames")"
  fi
done
{
  for k in "${!runs[@]}"; do echo "$k${runs[$k]}"; done
} | /usr/bin/python3 -c '
import json, platform, statistics, sys
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
out = {"cpu": cpu, "threads": int(sys.argv[1]), "rounds": int(sys.argv[2]), "frames": 85, "size": "640x480", "fps": {}, "runs": {}}
for line in sys.stdin:
    k, *v = line.split()
    out["runs"][k] = [float(x) for x in v]
    out["fps"][k] = statistics.median(out["runs"][k])
print(json.dumps(out, indent=1, sort_keys=True))
' "$threads" "$rounds"
