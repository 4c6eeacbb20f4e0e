#!/usr/bin/env bash
# Load test of `graspvs serve` on this machine: the server (--workers W, --threads 1) and the
# client (build/serve_load: C keep-alive connections posting a 640x480 PNG to /v1/grasp for T
# seconds, BAD of the requests garbage, truncated or over the body limit) share the cores. Then
# the same image through one `graspvs predict` process per request, for comparison.
#
#   scripts/bench/serve.sh GRASP_RUN [CLIENTS] [SECONDS] [WORKERS] [BAD]     (4, 10, 2, 0.1)
# GRASPVS / SERVE_LOAD override build/graspvs / build/serve_load. Prints one JSON object:
# the client's report (requests/s, p50/p99 ms, answers by kind and status, unexpected) and
# predict_per_process (requests/s of sequential predict processes).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
grasp=${1:?usage: scripts/bench/serve.sh GRASP_RUN [CLIENTS] [SECONDS] [WORKERS] [BAD]}
clients=${2:-4}
seconds=${3:-10}
workers=${4:-2}
bad=${5:-0.1}
bin=${GRASPVS:-$root/build/graspvs}
load=${SERVE_LOAD:-$root/build/serve_load}
image=$root/datasets/cornell-sample/pcd0100r.png
for b in "$bin" "$load"; do [[ -x $b ]] || { echo "serve.sh: $b not found (build it first)" >&2; exit 1; }; done
tmp=$(mktemp -d)
server=
cleanup() { [[ -n $server ]] && kill "$server" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT

# The body limit is 2 MiB here so that the oversized requests (3 MiB) stay cheap to send.
"$bin" --threads 1 -q serve --grasp-checkpoint "$grasp" --port 0 --workers "$workers" --max-body-bytes 2097152 \
  > "$tmp/port" 2> "$tmp/server.log" &
server=$!
for _ in $(seq 100); do [[ -s $tmp/port ]] && break; sleep 0.1; done
[[ -s $tmp/port ]] || { echo "serve.sh: the server did not start:" >&2; cat "$tmp/server.log" >&2; exit 1; }
port=$(head -1 "$tmp/port")
echo "serve.sh: server on port $port, $clients clients for $seconds s" >&2
"$load" --port "$port" --image "$image" --clients "$clients" --seconds "$seconds" --bad-fraction "$bad" \
  --oversize-bytes 3145728 > "$tmp/load.json" || true
kill -TERM "$server"
wait "$server" || { echo "serve.sh: the server did not exit cleanly:" >&2; tail -5 "$tmp/server.log" >&2; exit 1; }
server=

n=10
echo "serve.sh: $n predict processes, one after another" >&2
t0=$(date +%s.%N)
for _ in $(seq $n); do "$bin" --threads 2 -q predict --checkpoint "$grasp" --image "$image" --json > /dev/null; done
t1=$(date +%s.%N)
/usr/bin/python3 - "$tmp/load.json" "$n" "$t0" "$t1" "$workers" <<'PY'
import json, sys
load = json.load(open(sys.argv[1]))
n, t0, t1 = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
load.update({"cpu": cpu, "server_workers": int(sys.argv[5]), "server_threads": 1,
             "predict_per_process": {"requests": n, "requests_per_s": n / (t1 - t0)}})
print(json.dumps(load, indent=1, sort_keys=True))
PY
