"""Checks `graspvs export`'s files against the C++ module's own output (the C++ test suite runs it).

    /usr/bin/python3 python/tests/check_exports.py DIR

DIR holds, for each model m of grasp_cnn, grasp_fcn, vs1, vs2, vs3, vs4 that is present:
  m.weights.pt      the weights file (`graspvs export --format weights`), read by the Python twin
  m.torchscript.pt  a TorchScript module: forward(image) or forward(desired, current) -> raw output
  m.io.pt           torch.load gives {"inputs": [tensor, ...], "output": tensor}: the C++ module's
                    output on those inputs
For each, the twin (weights loaded into python/graspvs/nets.py) and the TorchScript module run on
the inputs, and each output's largest absolute difference from "output" is reported. Prints one
JSON line {"models": {m: {"twin": diff, "torchscript": diff}}, "tolerance": 1e-4}; exit status 0
if every difference is within the tolerance, 1 otherwise, or when DIR holds no model, or a model's
files are incomplete or unreadable (its entry then carries "error" and the failed diff is null).
"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))  # python/, for the graspvs package

import torch  # noqa: E402

from graspvs import weights  # noqa: E402

MODELS = ("grasp_cnn", "grasp_fcn", "vs1", "vs2", "vs3", "vs4")
TOLERANCE = 1e-4
SUFFIXES = ("weights", "torchscript", "io")


def _max_abs_diff(got, want: torch.Tensor) -> float:
    if isinstance(got, (tuple, list)) and len(got) == 1:
        got = got[0]
    if not isinstance(got, torch.Tensor):
        raise ValueError("the module returned a %s, not a tensor" % type(got).__name__)
    if tuple(got.shape) != tuple(want.shape):
        raise ValueError("output of shape %s, expected %s" % (list(got.shape), list(want.shape)))
    d = (got.detach().to(torch.float64) - want.detach().to(torch.float64)).abs()
    if d.numel() == 0:
        return 0.0
    if not bool(torch.isfinite(d).all()):
        raise ValueError("the output is not finite (or differs by infinity)")
    return float(d.max())


def _read_io(path: str):
    io = torch.load(path, map_location="cpu")
    if not isinstance(io, dict) or "inputs" not in io or "output" not in io:
        raise ValueError("%s: expected a dict with inputs and output" % path)
    inputs = list(io["inputs"])
    if not inputs or not all(isinstance(t, torch.Tensor) for t in inputs) or not isinstance(io["output"], torch.Tensor):
        raise ValueError("%s: inputs must be a non-empty list of tensors, output a tensor" % path)
    return [t.to(torch.float32) for t in inputs], io["output"]


def check_model(directory: str, m: str) -> dict:
    paths = {s: os.path.join(directory, "%s.%s.pt" % (m, s)) for s in SUFFIXES}
    entry = {"twin": None, "torchscript": None}
    missing = [os.path.basename(p) for p in paths.values() if not os.path.isfile(p)]
    if missing:
        entry["error"] = "missing " + ", ".join(missing)
        return entry
    errors = []
    try:
        inputs, want = _read_io(paths["io"])
    except Exception as e:  # noqa: BLE001  (any failure is this model's, reported)
        entry["error"] = "io: %s" % (e,)
        return entry
    with torch.no_grad():
        try:
            model, meta = weights.load(paths["weights"])
            if meta.get("model") != m:
                raise ValueError("%s: meta.model is %r" % (paths["weights"], meta.get("model")))
            entry["twin"] = _max_abs_diff(model(*inputs), want)
        except Exception as e:  # noqa: BLE001
            errors.append("twin: %s" % (e,))
        try:
            script = torch.jit.load(paths["torchscript"], map_location="cpu")
            script.eval()
            entry["torchscript"] = _max_abs_diff(script(*inputs), want)
        except Exception as e:  # noqa: BLE001
            errors.append("torchscript: %s" % (e,))
    if errors:
        entry["error"] = "; ".join(errors)
    return entry


def main(argv) -> int:
    if len(argv) != 2:
        print("usage: check_exports.py DIR", file=sys.stderr)
        return 2
    directory = argv[1]
    torch.set_num_threads(1)
    results = {}
    if os.path.isdir(directory):
        for m in MODELS:
            if any(os.path.isfile(os.path.join(directory, "%s.%s.pt" % (m, s))) for s in SUFFIXES):
                results[m] = check_model(directory, m)
    print(json.dumps({"models": results, "tolerance": TOLERANCE}))
    sys.stdout.flush()
    if not results:
        print("check_exports: %s holds no exported model (%s)" % (
            directory, ", ".join("%s.{weights,torchscript,io}.pt" % m for m in MODELS)), file=sys.stderr)
        return 1
    ok = True
    for m, e in results.items():
        for k in ("twin", "torchscript"):
            d = e.get(k)
            if d is None or not d <= TOLERANCE:
                ok = False
                print("check_exports: %s %s: %s" % (m, k, e.get("error") if d is None else
                                                    "max abs difference %.3g > %g" % (d, TOLERANCE)), file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
