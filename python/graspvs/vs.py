"""The VS CNNs' pre- and post-processing, as serve/vs_predictor.cc VsPredictor::Predict does it:
each image (8-bit BGR, any size) resized with INTER_AREA to the model's width x height (unless it
is that size already), ImageToInput, the network, then models/tensor_io.cc VelocitiesFromOutput:
output / scale -> [vx, vy, vz] m/s, [wx, wy, wz] rad/s.
"""
from typing import Any, List, Mapping

import cv2
import numpy as np
import torch

from .grasp import image_to_input, inputs_tensor


def prepare(meta: Mapping[str, Any], bgr: np.ndarray, which: str = "image") -> np.ndarray:
    """One image as the network's H x W x 3 float32 input (RGB, v / 127.5 - 1)."""
    opts = meta.get("options") or {}
    w, h = int(opts.get("width", 640)), int(opts.get("height", 360))
    if bgr is None or not isinstance(bgr, np.ndarray) or bgr.size == 0 or bgr.dtype != np.uint8 or bgr.ndim != 3 \
            or bgr.shape[2] != 3:
        raise ValueError("%s image: expected 8-bit BGR" % which)
    sized = bgr
    if bgr.shape[1] != w or bgr.shape[0] != h:
        sized = cv2.resize(bgr, (w, h), interpolation=cv2.INTER_AREA)
    return image_to_input(sized)


def velocities_from_output(output: torch.Tensor, scale) -> List[List[float]]:
    """VelocitiesFromOutput: [n, 6] in the network's units -> n velocities in m/s and rad/s."""
    if output.dim() != 2 or output.shape[1] != 6:
        raise ValueError("VS network output of shape %s" % (list(output.shape),))
    v = output.detach().to(torch.float32).contiguous().numpy().tolist()
    return [[row[a] / float(scale[0 if a < 3 else 1]) for a in range(6)] for row in v]


def velocity(model: torch.nn.Module, meta: Mapping[str, Any], desired_bgr: np.ndarray,
             current_bgr: np.ndarray) -> List[float]:
    """The camera velocity [vx, vy, vz (m/s), wx, wy, wz (rad/s)] taking `current` to `desired`."""
    if meta.get("kind", "vs") != "vs" or meta.get("model") not in ("vs1", "vs2", "vs3", "vs4"):
        raise ValueError("a %s model (%s), not a VS model" % (meta.get("kind"), meta.get("model")))
    scale = (meta.get("output") or {}).get("scale")
    if not scale or len(scale) != 2:
        raise ValueError("meta.output.scale must be [linear_scale, angular_scale]")
    d = inputs_tensor([prepare(meta, desired_bgr, "desired")])
    c = inputs_tensor([prepare(meta, current_bgr, "current")])
    with torch.no_grad():
        out = model(d, c)
    if not bool(torch.isfinite(out).all()):
        raise ValueError("%s: the network's output is not finite for this input" % meta.get("model"))
    return velocities_from_output(out, scale)[0]
