"""The grasp CNN's pre- and post-processing, as `graspvs predict` does it (C++ sources named per
function): an image of any size -> its centred window -> out_size x out_size -> the test-time
views -> the network -> decoded rectangles -> merged -> image pixels.

Rectangles are GraspRect(x, y, w, h, theta) in pixels and radians (geometry/rectangle.h): corners
p0..p3, p0->p1 the opening w, p1->p2 the plate h, theta = atan2(y1 - y0, x1 - x0).
"""
import math
from typing import Any, Dict, List, Mapping, NamedTuple, Sequence, Tuple

import cv2
import numpy as np
import torch

from .nets import GRASP_MODELS, grasp_outputs, grasp_rect_dims

CORNELL_SHORT_SIDE = 480  # serve/window.h kCornellShortSide


class GraspRect(NamedTuple):
    x: float
    y: float
    w: float
    h: float
    theta: float  # radians


class InputWindow(NamedTuple):
    ox: int
    oy: int
    side: int


Corners = List[Tuple[float, float]]


def _lround(v: float) -> int:
    """std::lround: halves away from zero."""
    f = math.floor(abs(v))
    r = f + 1 if abs(v) - f >= 0.5 else f
    return int(math.copysign(r, v))


# ---- geometry/rectangle.cc -------------------------------------------------------------------

def to_corners(r: GraspRect) -> Corners:
    """ToCorners: the canonical winding, p1 - p0 = w (cos, sin), p2 - p1 = h (-sin, cos)."""
    ux, uy = math.cos(r.theta), math.sin(r.theta)
    nx, ny = -uy, ux
    a, b = r.w / 2, r.h / 2
    return [(r.x - a * ux - b * nx, r.y - a * uy - b * ny),
            (r.x + a * ux - b * nx, r.y + a * uy - b * ny),
            (r.x + a * ux + b * nx, r.y + a * uy + b * ny),
            (r.x - a * ux + b * nx, r.y - a * uy + b * ny)]


def from_corners(c: Sequence[Tuple[float, float]]) -> GraspRect:
    """FromCorners: centre = mean of the corners, w = |p1 - p0|, h = |p2 - p1|, theta of p0->p1."""
    x = y = 0.0
    for p in c:
        x += p[0] / 4
        y += p[1] / 4
    w = math.hypot(c[1][0] - c[0][0], c[1][1] - c[0][1])
    h = math.hypot(c[2][0] - c[1][0], c[2][1] - c[1][1])
    theta = math.atan2(c[1][1] - c[0][1], c[1][0] - c[0][0])
    return GraspRect(x, y, w, h, theta)


# ---- serve/window.cc -------------------------------------------------------------------------

def centred_window(width: int, height: int, window: int = 320, short_side: int = CORNELL_SHORT_SIDE) -> InputWindow:
    """CentredWindow: the centred square of side lround(min(W, H) * window / 480), at most min(W, H)."""
    side = max(1, _lround(min(width, height) * float(window) / short_side))
    side = min(side, width, height)
    return InputWindow((width - side) // 2, (height - side) // 2, side)


def cut_window(image: np.ndarray, w: InputWindow, out_size: int = 224) -> np.ndarray:
    """CutWindow: the window resized to out_size x out_size with INTER_AREA (8-bit BGR in and out)."""
    if image is None or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise ValueError("expected an 8-bit colour image")
    roi = image[w.oy:w.oy + w.side, w.ox:w.ox + w.side]
    return cv2.resize(roi, (out_size, out_size), interpolation=cv2.INTER_AREA)


def window_to_image(r: GraspRect, w: InputWindow, out_size: int = 224) -> GraspRect:
    """WindowToImage: p_image = p_input * side / out_size + (ox, oy)."""
    s = float(w.side) / out_size
    return GraspRect(r.x * s + w.ox, r.y * s + w.oy, r.w * s, r.h * s, r.theta)


# ---- data/grasp_batches.cc -------------------------------------------------------------------

def image_to_input(bgr: np.ndarray) -> np.ndarray:
    """ImageToInput: 8-bit BGR H x W x 3 -> float32 H x W x 3, RGB, v / 127.5 - 1 (in float)."""
    rgb = bgr[:, :, ::-1].astype(np.float32)
    return rgb / np.float32(127.5) - np.float32(1.0)


def inputs_tensor(hwc: Sequence[np.ndarray]) -> torch.Tensor:
    """n H x W x 3 inputs -> an [n, 3, H, W] float32 tensor (channels-last memory, as
    models/tensor_io.cc InputTensor lays it out; the values are what matters)."""
    return torch.from_numpy(np.ascontiguousarray(np.stack(hwc, 0))).permute(0, 3, 1, 2)


# ---- data/augment.cc -------------------------------------------------------------------------

def test_time_views(window: np.ndarray, rotations: int = 1, mirror: bool = False
                    ) -> Tuple[List[np.ndarray], List[Tuple[float, ...]]]:
    """TestTimeViews: the window under `rotations` turns by k * 360 / rotations degrees about its
    centre (then each of them mirrored, with mirror), input as is first; with each view's 2x3 map
    (input pixels -> view pixels). warpAffine, INTER_LINEAR, BORDER_REPLICATE."""
    if not 1 <= rotations <= 64:
        raise ValueError("predict.rotations must be in [1, 64]")
    c = (window.shape[1] - 1) / 2.0
    size = (window.shape[1], window.shape[0])
    views, maps = [], []
    for m in range(2 if mirror else 1):
        for r in range(rotations):
            a = 2 * math.pi * r / rotations
            ca, sa = math.cos(a), math.sin(a)
            sx = -1.0 if m else 1.0
            A = (ca * sx, sa, c - ca * c - sa * c + (ca * 2 * c if m else 0.0),
                 -sa * sx, ca, c + sa * c - ca * c - (sa * 2 * c if m else 0.0))
            if m == 0 and r == 0:
                v = window
            else:
                M = np.array([A[0:3], A[3:6]], dtype=np.float64)
                v = cv2.warpAffine(window, M, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            views.append(v)
            maps.append(A)
    return views, maps


def merge_test_time_views(predictions: Sequence[GraspRect], maps: Sequence[Sequence[float]]) -> GraspRect:
    """MergeTestTimeViews: each view's rectangle (view pixels) mapped back through the inverse of its
    map by its corners; the mean centre, width and height, the angle by its doubled-angle vector."""
    if not predictions or len(predictions) != len(maps):
        raise ValueError("test-time augmentation: %d predictions for %d views" % (len(predictions), len(maps)))
    x = y = w = h = c2 = s2 = 0.0
    for p, A in zip(predictions, maps):
        det = A[0] * A[4] - A[1] * A[3]
        back = []
        for q in to_corners(p):
            u, v = q[0] - A[2], q[1] - A[5]
            back.append(((A[4] * u - A[1] * v) / det, (-A[3] * u + A[0] * v) / det))
        r = from_corners(back)
        x += r.x
        y += r.y
        w += r.w
        h += r.h
        c2 += math.cos(2 * r.theta)
        s2 += math.sin(2 * r.theta)
    n = float(len(predictions))
    return GraspRect(x / n, y / n, w / n, h / n, 0.5 * math.atan2(s2, c2))


# ---- data/grasp_codec.cc ---------------------------------------------------------------------

def decode(v: Sequence[float], angle: str = "theta", size: float = 224) -> GraspRect:
    """GraspTargetCodec::Decode: (x', y', w', h', theta' | cos 2t, sin 2t) -> a rectangle in input
    pixels. The outputs are floats; atan2 is taken in float as std::atan2(float, float) is."""
    hs = float(size) / 2
    f = [np.float32(t) for t in v]
    if angle == "theta":
        theta = float(f[4]) * (math.pi / 2)
    elif angle == "sincos":
        theta = 0.5 * float(np.arctan2(f[5], f[4]))
    else:
        raise ValueError("angle encoding must be theta or sincos, got %r" % (angle,))
    return GraspRect(float(f[0]) * hs + hs, float(f[1]) * hs + hs, abs(float(f[2])) * hs, abs(float(f[3])) * hs,
                     theta)


# ---- serve/grasp_predictor.cc ----------------------------------------------------------------

def rect_json(r: GraspRect) -> Dict[str, Any]:
    """GraspRectJson: {"x", "y", "w", "h", "theta_deg", "corners": [[x, y] x 4]}, unrounded."""
    return {"x": r.x, "y": r.y, "w": r.w, "h": r.h, "theta_deg": r.theta * 180.0 / math.pi,
            "corners": [[q[0], q[1]] for q in to_corners(r)]}


def _settings(meta: Mapping[str, Any]) -> Tuple[int, int, int, str, float, int, bool, int]:
    if meta.get("kind", "grasp") != "grasp" or meta.get("model") not in GRASP_MODELS:
        raise ValueError("a %s model (%s), not a grasp network (%s)" % (meta.get("kind"), meta.get("model"),
                                                                         ", ".join(GRASP_MODELS)))
    win = meta.get("window") or {}
    out = meta.get("output") or {}
    opts = meta.get("options") or {}
    pred = meta.get("predict") or {}
    out_size = int(win.get("out_size", opts.get("input_size", 224)))
    return (int(win.get("window", 320)), out_size, int(win.get("short_side", CORNELL_SHORT_SIDE)),
            str(out.get("angle", opts.get("angle", "theta"))), float(out.get("codec_size", out_size)),
            int(pred.get("rotations", 1)), bool(pred.get("mirror", False)),
            int(out.get("hypotheses", opts.get("hypotheses", 1))))


def best(v: Sequence[float], angle: str = "theta", hypotheses: int = 1) -> Sequence[float]:
    """GraspTargetCodec::Best: one input's outputs -> the top-scored rectangle's values (K rectangles,
    then K scores; the first on a tie); the outputs themselves when K is 1."""
    d = grasp_rect_dims(angle)
    if hypotheses == 1:
        return v
    scores = v[hypotheses * d:hypotheses * (d + 1)]
    k = max(range(hypotheses), key=lambda i: (scores[i], -i))
    return v[k * d:(k + 1) * d]


def predict_inputs(model: torch.nn.Module, inputs: torch.Tensor, angle: str, codec_size: float,
                   hypotheses: int = 1) -> List[GraspRect]:
    """GraspPredictor::PredictInputs: the network on [n, 3, S, S] inputs, each output decoded."""
    dims = grasp_outputs(angle, hypotheses)
    with torch.no_grad():
        out = model(inputs)
    out = out.detach().to(torch.float32).contiguous()
    if out.dim() != 2 or out.shape[1] != dims:
        raise ValueError("grasp network: %s outputs, its codec reads %d" % (list(out.shape), dims))
    if not bool(torch.isfinite(out).all()):
        raise ValueError("grasp network: the network's output is not finite for this input")
    return [decode(best(row, angle, hypotheses), angle, codec_size) for row in out.numpy().tolist()]


def predict_rect(model: torch.nn.Module, meta: Mapping[str, Any], bgr: np.ndarray) -> GraspRect:
    """GraspPredictor::Predict: one image of any size (8-bit BGR) -> the rectangle in its pixels
    (the mean over the test-time views when meta["predict"] asks for them)."""
    window, out_size, short_side, angle, codec_size, rotations, mirror, hypotheses = _settings(meta)
    if bgr is None or not isinstance(bgr, np.ndarray) or bgr.dtype != np.uint8 or bgr.ndim != 3 or bgr.shape[2] != 3:
        raise ValueError("expected an 8-bit colour image")
    w = centred_window(bgr.shape[1], bgr.shape[0], window, short_side)
    win = cut_window(bgr, w, out_size)
    if rotations * (2 if mirror else 1) == 1:
        r = predict_inputs(model, inputs_tensor([image_to_input(win)]), angle, codec_size, hypotheses)[0]
        return window_to_image(r, w, out_size)
    views, maps = test_time_views(win, rotations, mirror)
    rects = predict_inputs(model, inputs_tensor([image_to_input(v) for v in views]), angle, codec_size, hypotheses)
    return window_to_image(merge_test_time_views(rects, maps), w, out_size)


def predict(model: torch.nn.Module, meta: Mapping[str, Any], bgr: np.ndarray) -> Dict[str, Any]:
    """predict_rect as `graspvs predict --json` prints its "rect" (GraspRectJson)."""
    return rect_json(predict_rect(model, meta, bgr))


def text_line(r: GraspRect, ms: float) -> str:
    """apps/graspvs/cmd_predict.cc's line without --json."""
    return "grasp at (%.1f, %.1f), opening %.1f px, plate %.1f px, %.1f deg  [%.2f ms]" % (
        r.x, r.y, r.w, r.h, r.theta * 180.0 / math.pi, ms)
