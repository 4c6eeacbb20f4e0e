"""`graspvs export --format weights` files: a torch.load-able dict

    {"format": "graspvs-weights-1",
     "state_dict": {name: tensor},   # LibTorch's named_parameters() + named_buffers() names
     "meta": {"kind", "model", "options", "inputs", "normalisation", "output", ["window", "predict"], ...}}

load() reads one into the twin network (nets.py); make_meta()/save() write one from Python (for
tests, and for weights trained here that the C++ side should not need to read).
"""
import os
import pickle
import warnings
from typing import Any, Dict, Mapping, Optional, Tuple

import torch
import torch.nn as nn

from . import nets

FORMAT = "graspvs-weights-1"
NORMALISATION = {"channels": "RGB", "scale": 1.0 / 127.5, "offset": -1.0, "layout": "NCHW float32"}
CORNELL_SHORT_SIDE = 480  # serve/window.h kCornellShortSide


def _torch_load(path: str) -> Any:
    try:
        with warnings.catch_warnings():  # a TorchScript file: torch.load warns, then loads it (rejected below)
            warnings.simplefilter("ignore", UserWarning)
            return torch.load(path, map_location="cpu")
    except (RuntimeError, pickle.UnpicklingError, EOFError, AttributeError, ImportError, KeyError,
            IndexError, TypeError, ValueError, UnicodeDecodeError) as e:
        msg = str(e).strip().splitlines()
        raise ValueError("%s: not a graspvs weights file (torch.load: %s)" % (path, msg[0] if msg else type(e).__name__))


def read(path: str) -> Dict[str, Any]:
    """The file's dict, checked: "format" is graspvs-weights-1, "state_dict" and "meta" are there."""
    if not os.path.isfile(path):
        raise FileNotFoundError("%s: no such weights file" % path)
    d = _torch_load(path)
    if not isinstance(d, dict):
        raise ValueError("%s: not a graspvs weights file (torch.load gives a %s, not a dict; a run's checkpoint "
                         "or a TorchScript file? `graspvs export --format weights` writes one)" % (path, type(d).__name__))
    fmt = d.get("format")
    if fmt != FORMAT:
        raise ValueError("%s: not a graspvs weights file (format %r, expected %r)" % (path, fmt, FORMAT))
    sd, meta = d.get("state_dict"), d.get("meta")
    if not isinstance(sd, dict) or not all(isinstance(v, torch.Tensor) for v in sd.values()):
        raise ValueError("%s: a graspvs weights file without a state_dict of tensors" % path)
    if not isinstance(meta, dict) or "model" not in meta:
        raise ValueError("%s: a graspvs weights file without meta.model" % path)
    return d


def load(path: str) -> Tuple[nn.Module, Dict[str, Any]]:
    """(model, meta) from a weights file: the twin network built from meta, its weights loaded
    strictly (every name present, none left over), in eval mode, on the CPU."""
    d = read(path)
    meta = d["meta"]
    try:
        model = nets.build(meta)
    except (ValueError, TypeError, KeyError) as e:
        raise ValueError("%s: cannot build the network its meta describes: %s" % (path, e))
    sd = d["state_dict"]
    # Every name, exactly: load_state_dict alone would fill in a missing num_batches_tracked.
    want, got = set(model.state_dict()), set(sd)
    if want != got:
        missing, unexpected = sorted(want - got), sorted(got - want)
        raise ValueError("%s: the state dict does not fit a %s network: %s%s%s" % (
            path, meta["model"], "missing " + ", ".join(missing[:8]) if missing else "",
            "; " if missing and unexpected else "", "unexpected " + ", ".join(unexpected[:8]) if unexpected else ""))
    try:
        model.load_state_dict(sd, strict=True)
    except RuntimeError as e:
        raise ValueError("%s: the state dict does not fit a %s network: %s" % (path, meta["model"], e))
    model.eval()
    return model, meta


def make_meta(model_name: str, options: Optional[Mapping[str, Any]] = None, *,
              linear_scale: float = 100.0, angular_scale: float = 57.29577951308232,
              window: int = 320, rotations: int = 1, mirror: bool = False,
              config: str = "", checkpoint: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The meta dict `graspvs export` writes, for a network built here (C++ defaults for the rest)."""
    o = dict(options or {})
    if model_name in nets.GRASP_MODELS:
        s = int(o.get("input_size", 224))
        cells = nets.trunk_output_side(s, False) ** 2 if model_name == "grasp_fcn" else 1
        opts = {"input_size": s, "dropout": float(o.get("dropout", 0.5)),
                "angle": str(o.get("angle", "theta")), "hypotheses": int(o.get("hypotheses", cells)),
                "angle_anchors": int(o.get("angle_anchors", 1)), "head_channels": int(o.get("head_channels", 128)),
                "head_layers": int(o.get("head_layers", 1))}
        k = opts["hypotheses"] * opts["angle_anchors"]  # the codec's rectangles: grasp_fcn's cells x anchors
        meta: Dict[str, Any] = {
            "kind": "grasp", "model": model_name, "options": opts,
            "inputs": [{"name": "image", "shape": [1, 3, s, s]}],
            "output": {"name": "grasp", "dims": nets.grasp_outputs(opts["angle"], k), "angle": opts["angle"],
                       "hypotheses": k, "codec_size": s,
                       "units": "x' = (x - S/2) / (S/2), y' likewise, w' = w / (S/2), h' = h / (S/2), S = codec_size; "
                                "theta: theta' = theta / (pi/2); sincos: cos 2 theta, sin 2 theta; with hypotheses K "
                                "> 1: K such rectangles, then K scores, the top-scored rectangle is the answer"},
            "window": {"window": int(window), "out_size": s, "short_side": CORNELL_SHORT_SIDE},
            "predict": {"rotations": int(rotations), "mirror": bool(mirror)},
        }
    elif model_name in nets.VS_MODELS:
        opts = {"width": int(o.get("width", 640)), "height": int(o.get("height", 360)),
                "dropout": float(o.get("dropout", 0.5)),
                "corr_max_displacement": int(o.get("corr_max_displacement", 4)),
                "corr_stride": int(o.get("corr_stride", 2)), "fine_grid": bool(o.get("fine_grid", False))}
        shape = [1, 3, opts["height"], opts["width"]]
        meta = {
            "kind": "vs", "model": model_name, "options": opts,
            "inputs": [{"name": "desired", "shape": shape}, {"name": "current", "shape": list(shape)}],
            "output": {"name": "velocity", "dims": 6, "scale": [float(linear_scale), float(angular_scale)],
                       "units": "output[0:3] / scale[0] = (vx, vy, vz) in m/s, output[3:6] / scale[1] = "
                                "(wx, wy, wz) in rad/s: the camera velocity taking the current view to the "
                                "desired one (lambda = 1), in the current camera frame"},
        }
    else:
        raise ValueError("unknown model %r" % (model_name,))
    meta["normalisation"] = dict(NORMALISATION)
    meta["graspvs_version"] = "0.1.0"
    meta["config"] = config
    meta["checkpoint"] = dict(checkpoint or {"path": "", "step": 0, "epoch": 0})
    return meta


def make_weights(model: nn.Module, meta: Mapping[str, Any]) -> Dict[str, Any]:
    """The file's dict for `model` (its state dict, detached, on the CPU) and `meta`."""
    sd = {k: v.detach().cpu().clone() for k, v in model.state_dict().items()}
    return {"format": FORMAT, "state_dict": sd, "meta": dict(meta)}


def save(path: str, model: nn.Module, meta: Mapping[str, Any]) -> None:
    torch.save(make_weights(model, meta), path)
