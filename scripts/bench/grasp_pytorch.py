"""The PyTorch peer of `graspvs bench`: the same grasp CNN (lib/graspvs/models/grasp_net.cc, as
python/graspvs/nets.py defines it for the Python twin) in Debian's PyTorch (python3-torch 1.13, the
same libtorch, oneDNN and OpenBLAS that graspvs links).

Prints one JSON object:
  eager_ms   median batch-1 latency, eval mode, channels-last input and weights, no_grad
  script_ms  the same through torch.jit.optimize_for_inference(torch.jit.script(model))
             (frozen, batch norm folded, oneDNN prepacked convolutions with fused ReLU)
  train      images/s at batch 144, channels-last, eager, dropout on, MSE + torch.optim.NAdam
             (lr 0.002, eps 1e-7, foreach), random data in memory (no data pipeline), over >= 5
             steps after 2 warm-up steps

Usage: /usr/bin/python3 scripts/bench/grasp_pytorch.py [threads] [runs] [train_steps]
(threads default 2, runs default 200, train_steps default 5). scripts/bench/grasp.sh runs it
beside graspvs.
"""
import json
import os
import statistics
import sys
import time

import torch
import torch.nn.functional as F

# The network: python/graspvs/nets.py, the Python twin's (one definition for the twin and this bench):
# conv 32 (3x3 s2 p1) + BN + pool; conv 164 (3x3 s2 p1) + BN + pool; conv 96 (3x3 p1) + BN;
# conv 128 (3x3) + pool; flatten 4,608; FC 256 + dropout 0.5; FC 256; linear 5.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from graspvs.nets import GraspNet  # noqa: E402


def median_ms(fn, x, runs, warmup=10):
    for _ in range(warmup):
        fn(x)
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn(x)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    runs = max(100, int(sys.argv[2]) if len(sys.argv) > 2 else 200)
    steps = max(5, int(sys.argv[3]) if len(sys.argv) > 3 else 5)
    torch.set_num_interop_threads(1)  # as graspvs does (serve/runtime.cc)
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    cl = torch.channels_last

    model = GraspNet().to(memory_format=cl).eval()
    x = torch.randn(1, 3, 224, 224).to(memory_format=cl)
    with torch.no_grad():
        eager_ms = median_ms(model, x, runs)
        script = torch.jit.optimize_for_inference(torch.jit.script(model))
        script_ms = median_ms(script, x, runs, warmup=20)  # the first calls specialise the graph

    train_model = GraspNet().to(memory_format=cl).train()
    # Keras' eps; foreach=True is the 1.13 code path whose update matches Keras 2.2.4's Nadam
    # (the single-tensor default counts mu_t twice; see lib/graspvs/optim/nadam.h).
    opt = torch.optim.NAdam(train_model.parameters(), lr=0.002, eps=1e-7, foreach=True)
    batch = 144
    xb = torch.randn(batch, 3, 224, 224).to(memory_format=cl)
    yb = torch.randn(batch, 5)

    def step():
        opt.zero_grad(set_to_none=True)
        loss = F.mse_loss(train_model(xb), yb)
        loss.backward()
        opt.step()

    for _ in range(2):
        step()
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    train_s = time.perf_counter() - t0

    print(json.dumps({
        "torch": torch.__version__, "threads": torch.get_num_threads(), "runs": runs,
        "eager_ms": round(eager_ms, 4), "script_ms": round(script_ms, 4),
        "train": {"batch": batch, "steps": steps, "img_per_s": round(batch * steps / train_s, 2)},
    }))


if __name__ == "__main__":
    main()
