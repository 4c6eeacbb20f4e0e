#!/usr/bin/python3
"""Does a grasp model's answer hold when the object moves a little? Each photo shifted by (dx, dy)
source pixels on a grid (edges replicated), predicted whole through `graspvs serve` (predict's
window rule, the checkpoint's test-time views), the rectangle moved back by (-dx, -dy) and scored
against the photo's labels by `graspvs score` (the one metric). A model whose answer flips
between shifts of a fraction of a cell is at the mercy of where the object lands against its
cells, as in the grasp benchmark, where the servo ends at the same pose every attempt.

  scripts/grasp_shift.py RUN [--root datasets/cornell-sample] [--ids 100,102,...] [--shifts=-40,-20,0,20,40]
                             [--graspvs build/graspvs]

Prints one JSON object: {"run", "shifts", "per_image": [{"id", "correct", "views", "pattern",
"centres"}], "per_shift": {"dx,dy": correct}, "correct", "views"}; pattern is one 0/1 per shift
and centres one [x, y] (the rectangle's centre, moved back into the photo) per shift, dy outer.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
import urllib.request

import cv2
import numpy as np

from cornell_score import score


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--root", default="datasets/cornell-sample")
    ap.add_argument("--ids", default="", help="image ids, comma-separated (default: every pcd*r.png)")
    ap.add_argument("--shifts", default="-40,-20,0,20,40")
    ap.add_argument("--graspvs", default="build/graspvs")
    a = ap.parse_args()
    shifts = [int(v) for v in a.shifts.split(",")]
    if a.ids:
        ids = [int(v) for v in a.ids.split(",")]
    else:
        ids = sorted(int(os.path.basename(p)[3:7]) for p in glob.glob(os.path.join(a.root, "pcd*r.png")))
    if not ids:
        sys.exit(f"grasp_shift.py: no pcd*r.png images in {a.root}")
    for i in ids:
        for suffix in ("r.png", "cpos.txt"):
            if not os.path.isfile(os.path.join(a.root, f"pcd{i:04d}{suffix}")):
                sys.exit(f"grasp_shift.py: {a.root}/pcd{i:04d}{suffix} not found")
    # The server logs a line per request: to a file, never a pipe nobody drains (it would block).
    log = tempfile.TemporaryFile(mode="w+")
    server = subprocess.Popen([a.graspvs, "--threads", "1", "serve", "--grasp-checkpoint", a.run, "--port", "0",
                               "--workers", "1"], stdout=subprocess.PIPE, stderr=log, text=True)
    try:
        line = server.stdout.readline().strip()
        if not line.isdigit():
            server.wait(timeout=30)
            log.seek(0)
            sys.exit(f"grasp_shift.py: graspvs serve did not start: {log.read().strip()}")
        url = f"http://127.0.0.1:{line}/v1/grasp"
        out = {"run": a.run, "shifts": shifts, "per_image": [], "per_shift": {}}
        for i in ids:
            image = cv2.imread(os.path.join(a.root, f"pcd{i:04d}r.png"))
            rects, centres = [], []
            for dy in shifts:
                for dx in shifts:
                    m = np.float32([[1, 0, dx], [0, 1, dy]])
                    view = cv2.warpAffine(image, m, (image.shape[1], image.shape[0]), borderMode=cv2.BORDER_REPLICATE)
                    body = cv2.imencode(".png", view)[1].tobytes()
                    req = urllib.request.Request(url, data=body, headers={"Content-Type": "image/png"})
                    rect = json.load(urllib.request.urlopen(req))["rect"]
                    rects.append([(x - dx, y - dy) for x, y in rect["corners"]])
                    centres.append([rect["x"] - dx, rect["y"] - dy])
            try:
                ok = [int(p["success"]) for p in score(a.graspvs, os.path.join(a.root, f"pcd{i:04d}cpos.txt"), rects)]
            except RuntimeError as e:
                sys.exit(f"grasp_shift.py: {e}")
            out["per_image"].append({"id": i, "correct": sum(ok), "views": len(ok),
                                     "pattern": "".join(map(str, ok)), "centres": centres})
            for k, (dy, dx) in enumerate((dy, dx) for dy in shifts for dx in shifts):
                key = f"{dx},{dy}"
                out["per_shift"][key] = out["per_shift"].get(key, 0) + ok[k]
            print(f"pcd{i:04d}: {sum(ok)} / {len(ok)} shifts", file=sys.stderr)
        out["correct"] = sum(r["correct"] for r in out["per_image"])
        out["views"] = sum(r["views"] for r in out["per_image"])
        print(json.dumps(out))
    finally:
        server.terminate()
        server.wait(timeout=30)


if __name__ == "__main__":
    main()
