"""The PyTorch peer of graspvs training, at its best: the same networks (python/graspvs/nets.py,
the Python twin's), random data in memory (no data pipeline), channels-last, eager, dropout on,
MSE, the paper's optimisers (the grasp CNN: NAdam lr 0.002, eps 1e-7, foreach; the VS models:
Adam lr 0.001). Run it with glibc keeping freed memory (MALLOC_MMAP_MAX_=0
MALLOC_TRIM_THRESHOLD_=1073741824; scripts/bench/train.sh sets them): about 7x faster here.

precision float32, or bfloat16: the forward under torch.autocast("cpu", torch.bfloat16), the
loss in float32 (what graspvs's train.precision=bfloat16 does).

Prints one JSON object: {"torch", "threads", "model", "batch", "width", "height", "precision",
"steps", "samples_per_s", "step_s": [...]}: samples (images or image pairs) per second, the
median over `steps` timed steps after 2 warm-up steps.

Usage: /usr/bin/python3 scripts/bench/train_pytorch.py MODEL [threads] [batch] [width] [height]
       [precision] [steps]
  MODEL grasp (224x224 input; width/height ignored) or vs1..vs4 (two width x height images);
  defaults: 2 threads, batch 144 (grasp) / 32 (vs), 320x180, float32, 10 steps.
"""
import json
import os
import statistics
import sys
import time

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from graspvs.nets import VS_CLASSES, GraspNet  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    name = sys.argv[1]
    if name != "grasp" and name not in VS_CLASSES:
        sys.exit(f"train_pytorch.py: MODEL must be grasp or one of {', '.join(VS_CLASSES)}, not '{name}'")
    arg = lambda i, default: sys.argv[i] if len(sys.argv) > i else default
    threads = int(arg(2, 2))
    batch = int(arg(3, 144 if name == "grasp" else 32))
    w, h = int(arg(4, 320)), int(arg(5, 180))
    precision = arg(6, "float32")
    steps = max(3, int(arg(7, 10)))
    if precision not in ("float32", "bfloat16"):
        sys.exit(f"train_pytorch.py: precision must be float32 or bfloat16, not '{precision}'")
    torch.set_num_interop_threads(1)  # as graspvs does (serve/runtime.cc)
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    cl = torch.channels_last

    if name == "grasp":
        model = GraspNet().to(memory_format=cl).train()
        inputs = (torch.randn(batch, 3, 224, 224).to(memory_format=cl),)
        target = torch.randn(batch, 5)
        opt = torch.optim.NAdam(model.parameters(), lr=0.002, eps=1e-7, foreach=True)
        w = h = 224
    else:
        model = VS_CLASSES[name](w, h).to(memory_format=cl).train()
        inputs = tuple(torch.randn(batch, 3, h, w).to(memory_format=cl) for _ in range(2))
        target = torch.randn(batch, 6)
        opt = torch.optim.Adam(model.parameters(), lr=0.001, foreach=True)

    def step():
        opt.zero_grad(set_to_none=True)
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=precision == "bfloat16"):
            out = model(*inputs)
        loss = F.mse_loss(out.float(), target)
        loss.backward()
        opt.step()

    for _ in range(2):
        step()
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        step()
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    print(json.dumps({
        "torch": torch.__version__, "threads": torch.get_num_threads(), "model": name, "batch": batch,
        "width": w, "height": h, "precision": precision, "steps": steps,
        "samples_per_s": round(batch / med, 2), "step_s": [round(t, 4) for t in times],
    }))


if __name__ == "__main__":
    main()
