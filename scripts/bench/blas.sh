#!/usr/bin/env bash
# Why libopenblas0-openmp is a dependency: LibTorch's matrix product on OpenBLAS vs on Debian's
# reference BLAS, side by side in one run. Usage: scripts/bench/blas.sh [threads] [n]
set -euo pipefail
here=$(dirname "$0")
threads=${1:-2}
n=${2:-512}
ref_dir=/usr/lib/x86_64-linux-gnu/blas
openblas=$(/usr/bin/python3 "$here/blas.py" "$threads" "$n")
reference=$(LD_LIBRARY_PATH=$ref_dir /usr/bin/python3 "$here/blas.py" "$threads" "$n")
/usr/bin/python3 - "$openblas" "$reference" <<'PY'
import json, sys
o, r = json.loads(sys.argv[1]), json.loads(sys.argv[2])
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print(json.dumps({"cpu": cpu, "threads": o["threads"], "n": o["n"],
                  "openblas_ms": round(o["median_ms"], 3), "reference_ms": round(r["median_ms"], 3),
                  "ratio": round(r["median_ms"] / o["median_ms"], 1)}))
PY
