"""Batch-1 latency of exported graspvs models in the runtimes docs/export.md names: the Python twin
(python/graspvs, eager PyTorch) on the weights file, torch.jit.load on the TorchScript file and
OpenCV's DNN module (cv2.dnn, Debian's python3-opencv) on the ONNX file, and the largest
difference of each from the twin's output on the same random input.

Usage: /usr/bin/python3 scripts/bench/export_runtimes.py THREADS RUNS BASE...
  BASE: the path stem of one model's three files (BASE.weights.pt, BASE.torchscript.pt, BASE.onnx)
Prints one JSON object: {"threads", "runs", "models": {model: {"twin_ms", "torchscript_ms",
"opencv_dnn_ms", "torchscript_diff", "opencv_dnn_diff", "bytes": {...}}}}.
"""
import json
import os
import statistics
import sys
import time

import cv2
import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import graspvs  # noqa: E402


def median_ms(fn, runs, warmup=10):
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main():
    threads, runs, bases = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3:]
    torch.set_num_interop_threads(1)
    torch.set_num_threads(threads)
    torch.set_flush_denormal(True)
    cv2.setNumThreads(threads)
    result = {}
    for base in bases:
        twin, meta = graspvs.load(base + ".weights.pt")
        script = torch.jit.load(base + ".torchscript.pt").eval()
        net = cv2.dnn.readNetFromONNX(base + ".onnx")
        net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
        torch.manual_seed(0)
        inputs = [torch.rand(i["shape"]) * 2 - 1 for i in meta["inputs"]]
        names = [i["name"] for i in meta["inputs"]]
        out_name = meta["output"]["name"]

        def dnn():
            for n, x in zip(names, inputs):
                net.setInput(x.numpy(), n)
            return net.forward(out_name)

        with torch.no_grad():
            want = twin(*inputs)
            row = {
                "twin_ms": median_ms(lambda: twin(*inputs), runs),
                "torchscript_ms": median_ms(lambda: script(*inputs), runs),
                "opencv_dnn_ms": median_ms(dnn, runs),
                "torchscript_diff": float((script(*inputs) - want).abs().max()),
                "opencv_dnn_diff": float(np.abs(dnn() - want.numpy()).max()),
                "bytes": {f: os.path.getsize(base + s) for f, s in
                          (("weights", ".weights.pt"), ("torchscript", ".torchscript.pt"), ("onnx", ".onnx"))},
                "input": [list(x.shape) for x in inputs],
            }
        result[meta["model"]] = {k: (round(v, 4) if isinstance(v, float) and k.endswith("_ms") else v)
                                 for k, v in row.items()}
    print(json.dumps({"threads": threads, "runs": runs, "torch": torch.__version__, "opencv": cv2.__version__,
                      "models": result}))


if __name__ == "__main__":
    main()
