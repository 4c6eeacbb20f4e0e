#!/usr/bin/python3
"""How much does the Cornell rule reward a rectangle's size rather than its grasp? Re-scores the
predictions of finished cross-validations (`graspvs cv` folders: each fold's score.json keeps
every image's predicted rectangle) with the opening w and the plate size h scaled by each pair of
factors, centre and angle unchanged, through `graspvs score` (the one metric), and prints the
accuracy for each pair, plus the median ratio of the predicted w and h to the labelled rectangle
nearest in centre (is the model's size calibrated?).

  scripts/grasp_rule_slack.py CV_DIR... [--root datasets/cornell-sample] [--graspvs build/graspvs]

Nothing trains and nothing is predicted again: one `graspvs score` per image and folder.
Prints one JSON object ({"scales", "runs": [{"run", "images", "correct": [[n per h scale] per w
scale], "w_ratio", "h_ratio"}]}) and a table per folder on stderr.
"""
import argparse
import glob
import json
import math
import os
import statistics
import sys

from cornell_score import score

SCALES = [0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.5]


def corners(x, y, w, h, theta):
    """The CGD corner order: p0 -> p1 is the opening w, p1 -> p2 the plate size h."""
    c, s = math.cos(theta), math.sin(theta)
    return [(x + c * dx - s * dy, y + s * dx + c * dy)
            for dx, dy in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))]


def read_labels(path):
    pts = []
    for line in open(path):
        p = line.split()
        if len(p) >= 2:
            pts.append((float(p[0]), float(p[1])))
    rects = [pts[i:i + 4] for i in range(0, len(pts) - 3, 4)]
    return [r for r in rects if not any(math.isnan(v) for q in r for v in q)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--root", default="datasets/cornell-sample")
    ap.add_argument("--graspvs", default="build/graspvs")
    a = ap.parse_args()
    out = {"scales": SCALES, "runs": []}
    for run in a.runs:
        scores = sorted(glob.glob(os.path.join(run, "fold_*", "score.json")))
        if not scores:
            sys.exit(f"grasp_rule_slack.py: {run} has no fold_*/score.json: give a finished cv folder")
        correct = [[0] * len(SCALES) for _ in SCALES]
        w_ratio, h_ratio, images = [], [], 0
        for path in scores:
            for im in json.load(open(path))["per_image"]:
                r = im["rect"]
                gt = os.path.join(a.root, f"pcd{im['id']:04d}cpos.txt")
                if not os.path.isfile(gt):
                    sys.exit(f"grasp_rule_slack.py: {gt} not found (image {im['id']} of {path})")
                theta = math.radians(r["theta_deg"])
                rects = [corners(r["x"], r["y"], r["w"] * sw, r["h"] * sh, theta) for sw in SCALES for sh in SCALES]
                try:
                    ok = [p["success"] for p in score(a.graspvs, gt, rects)]
                except RuntimeError as e:
                    sys.exit(f"grasp_rule_slack.py: {e}")
                base = ok[SCALES.index(1.0) * len(SCALES) + SCALES.index(1.0)]
                if base != im["success"]:
                    sys.exit(f"grasp_rule_slack.py: image {im['id']} of {path}: score disagrees with cv")
                for i in range(len(SCALES)):
                    for j in range(len(SCALES)):
                        correct[i][j] += ok[i * len(SCALES) + j]
                # Size against the label nearest in centre.
                near = min(read_labels(gt), key=lambda L: math.hypot(sum(p[0] for p in L) / 4 - r["x"],
                                                                     sum(p[1] for p in L) / 4 - r["y"]))
                w_ratio.append(r["w"] / math.dist(near[0], near[1]))
                h_ratio.append(r["h"] / math.dist(near[1], near[2]))
                images += 1
        row = {"run": run, "images": images, "correct": correct,
               "w_ratio": statistics.median(w_ratio), "h_ratio": statistics.median(h_ratio)}
        out["runs"].append(row)
        print(f"{run}: {images} images; median predicted / nearest label: w {row['w_ratio']:.3f}, "
              f"h {row['h_ratio']:.3f}; correct with w x (rows) and h x (columns):", file=sys.stderr)
        print("        " + " ".join(f"{s:5.1f}" for s in SCALES), file=sys.stderr)
        for sw, line in zip(SCALES, correct):
            print(f"  {sw:4.1f}  " + " ".join(f"{n:5d}" for n in line), file=sys.stderr)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
