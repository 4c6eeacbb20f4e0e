"""`graspvs predict --image` in Python, from an exported weights file:

    PYTHONPATH=python /usr/bin/python3 -m graspvs.predict --weights grasp.weights.pt --image IMG [--json]

prints what `graspvs predict --checkpoint RUN --image IMG [--json]` prints: the line
"grasp at (x, y), opening w px, plate h px, theta deg  [ms]" or the JSON object
{"ms": ..., "rect": {"corners", "h", "theta_deg", "w", "x", "y"}} (keys sorted, no spaces, as
nlohmann::json dumps it). "ms" is this process's own time for one prediction after a warm-up.
Errors go to stderr with exit status 1.
"""
import argparse
import json
import os
import sys
import time

import cv2
import numpy as np
import torch

from . import grasp, weights

MAX_IMAGE_PIXELS = 50000000  # graspvs --max-image-pixels default


def read_image(path: str, max_pixels: int = MAX_IMAGE_PIXELS) -> np.ndarray:
    """data/image_io.cc ReadImage: the file's bytes through cv2.imdecode(IMREAD_COLOR), 8-bit BGR."""
    if not os.path.isfile(path):
        raise FileNotFoundError("%s: no such image file" % path)
    data = np.fromfile(path, dtype=np.uint8)
    if data.size == 0:
        raise ValueError("%s: empty, not an image" % path)
    img = cv2.imdecode(data, cv2.IMREAD_COLOR)
    if img is None or img.size == 0:
        raise ValueError("%s: not an image OpenCV can decode" % path)
    if img.shape[0] * img.shape[1] > max_pixels:
        raise ValueError("%s: %d x %d pixels is over the limit of %d" % (path, img.shape[1], img.shape[0], max_pixels))
    return img


def dumps(obj) -> str:
    """JSON as nlohmann::json::dump() writes it: keys sorted, no spaces."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m graspvs.predict",
                                 description="predict a grasp rectangle on one image (any size) with an exported "
                                             "graspvs weights file, as `graspvs predict` does")
    ap.add_argument("--weights", required=True, help="a `graspvs export --format weights` file")
    ap.add_argument("--image", required=True, help="RGB image (PNG, JPEG, ...)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--threads", type=int, default=0, help="torch threads (default: torch's own)")
    args = ap.parse_args(argv)
    try:
        if args.threads > 0:
            torch.set_num_threads(args.threads)
        img = read_image(args.image)
        model, meta = weights.load(args.weights)
        if meta.get("kind") != "grasp":
            raise ValueError("%s: a %s model (%s), not a grasp CNN's" % (args.weights, meta.get("kind"),
                                                                          meta.get("model")))
        try:
            grasp.predict_rect(model, meta, img)  # warm-up, as graspvs predict does
            t0 = time.perf_counter()
            r = grasp.predict_rect(model, meta, img)
            ms = (time.perf_counter() - t0) * 1e3
        except ValueError as e:
            raise ValueError("%s: %s" % (args.image, e))
    except (OSError, ValueError) as e:
        print("graspvs.predict: error: %s" % (e,), file=sys.stderr)
        return 1
    if args.json:
        print(dumps({"rect": grasp.rect_json(r), "ms": ms}))
    else:
        print(grasp.text_line(r, ms))
    return 0


if __name__ == "__main__":
    sys.exit(main())
