"""Times LibTorch's float32 matrix product (Debian's libtorch, through python3-torch) on the
BLAS that libblas.so.3 resolves to. scripts/bench/blas.sh runs it once per BLAS and prints the
ratio; run directly, it measures whatever BLAS the system selects."""
import json
import statistics
import sys
import time

import torch

threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
n = int(sys.argv[2]) if len(sys.argv) > 2 else 512
torch.set_num_threads(threads)
a, b = torch.randn(n, n), torch.randn(n, n)
torch.mm(a, b)  # warm-up
runs = []
for _ in range(7):
    t0 = time.perf_counter()
    torch.mm(a, b)
    runs.append(time.perf_counter() - t0)
ms = statistics.median(runs) * 1e3
print(json.dumps({"n": n, "threads": threads, "median_ms": ms, "gflops": 2 * n**3 / ms / 1e6}))
