"""Median samples/s of a graspvs run folder's training steps after the first `skip` (default 4):
batch_size / seconds of each "step" line of RUN/metrics.jsonl, so that start-up and validation
are left out. scripts/bench/scaling.sh and train.sh time `graspvs train` with it.

Usage: /usr/bin/python3 scripts/bench/step_rate.py RUN [skip]
"""
import json
import statistics
import sys

if len(sys.argv) < 2:
    sys.exit(__doc__)
skip = int(sys.argv[2]) if len(sys.argv) > 2 else 4
with open(sys.argv[1] + "/metrics.jsonl") as f:
    steps = [s for s in map(json.loads, f) if s["kind"] == "step"][skip:]
if not steps:
    sys.exit(f"step_rate.py: {sys.argv[1]}/metrics.jsonl has no step after the first {skip}")
print(statistics.median(s["batch_size"] / s["seconds"] for s in steps))
