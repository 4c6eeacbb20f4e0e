"""The PyTorch peer of `graspvs bench` for the VS CNNs: Models 1-4 as lib/graspvs/models/vs_nets.h
builds them (python/graspvs/nets.py: the Python twin's networks), in Debian's PyTorch (python3-torch
1.13: the same libtorch, oneDNN and OpenBLAS that graspvs links), batch 1, two 640x360 images by
default.

Prints one JSON object: {"torch", "threads", "runs", "width", "height", "models": {"vs1":
{"eager_ms", "script_ms", "params", "layouts"}, ...}} with
  eager_ms   median batch-1 latency, eval mode, no_grad: the better of NCHW and channels-last
             (inputs and weights), as "layouts" lists them both
  script_ms  the same through torch.jit.optimize_for_inference(torch.jit.script(model))
             (frozen, batch norm folded, oneDNN prepacked convolutions with fused ReLU)
  params     trainable parameters (a check that the architectures are graspvs's)

PyTorch allocates every activation per call; with glibc's default thresholds the multi-MB maps
at 640x360 go back to the kernel after each call and are page-faulted in again, which makes its
latency swing between ~5 and ~40 ms here. MALLOC_MMAP_THRESHOLD_=33554432 and
MALLOC_TRIM_THRESHOLD_=268435456 in the environment remove that (vs.sh sets them by default).

Usage: /usr/bin/python3 scripts/bench/vs_pytorch.py [threads] [runs] [models] [width] [height]
(defaults 2, 50, vs1,vs2,vs3,vs4, 640, 360). scripts/bench/vs.sh runs it beside graspvs.
"""
import json
import os
import statistics
import sys
import time

import torch

# The networks: python/graspvs/nets.py, the Python twin's (one definition for the twin and this bench).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from graspvs.nets import VS_CLASSES as MODELS  # noqa: E402  (vs1..vs4 -> Vs1..Vs4(width, height))


def median_ms(fn, d, c, runs, warmup=10):
    for _ in range(warmup):
        fn(d, c)
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn(d, c)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    names = sys.argv[3].split(",") if len(sys.argv) > 3 else list(MODELS)
    w = int(sys.argv[4]) if len(sys.argv) > 4 else 640
    h = int(sys.argv[5]) if len(sys.argv) > 5 else 360
    torch.set_num_interop_threads(1)  # as graspvs does (serve/runtime.cc)
    torch.set_num_threads(threads)
    torch.set_flush_denormal(True)
    d0 = torch.rand(1, 3, h, w) * 2 - 1
    c0 = torch.rand(1, 3, h, w) * 2 - 1
    result = {}
    for name in names:
        layouts = {}
        for layout, fmt in (("nchw", torch.contiguous_format), ("channels_last", torch.channels_last)):
            torch.manual_seed(0)
            model = MODELS[name](w, h).to(memory_format=fmt).eval()
            params = sum(p.numel() for p in model.parameters() if p.requires_grad)
            d, c = d0.to(memory_format=fmt), c0.to(memory_format=fmt)
            with torch.no_grad():
                eager_ms = median_ms(model, d, c, runs)
                script = torch.jit.optimize_for_inference(torch.jit.script(model))
                script_ms = median_ms(script, d, c, runs, warmup=20)  # the first calls specialise the graph
            layouts[layout] = {"eager_ms": round(eager_ms, 4), "script_ms": round(script_ms, 4)}
        result[name] = {"eager_ms": min(l["eager_ms"] for l in layouts.values()),
                        "script_ms": min(l["script_ms"] for l in layouts.values()),
                        "params": params, "layouts": layouts}
    print(json.dumps({"torch": torch.__version__, "threads": torch.get_num_threads(), "runs": runs,
                      "width": w, "height": h, "models": result}))


if __name__ == "__main__":
    main()
