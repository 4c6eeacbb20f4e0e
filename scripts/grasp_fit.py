#!/usr/bin/python3
"""Does a grasp model fit the photos it trained on? Whole-image accuracy (predict's window, the
Cornell rule through `graspvs score`) of one run's model on every image of a Cornell folder, split
into the images of the run's training split and the others, and each miss with its best Jaccard.

  scripts/grasp_fit.py RUN [--root datasets/cornell-sample] [--graspvs build/graspvs]

RUN is a grasp run folder (a cv fold's too: runs/cv/NAME/fold_K); its splits.json says which
images it trained on. One `graspvs predict` process per image (about 1.5 s each on 2 cores).
Prints one JSON object.
"""
import argparse
import glob
import json
import os
import re
import subprocess
import sys

from cornell_score import score


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--root", default="datasets/cornell-sample")
    ap.add_argument("--graspvs", default="build/graspvs")
    a = ap.parse_args()
    splits_path = os.path.join(a.run, "splits.json")
    if not os.path.isfile(splits_path):
        sys.exit(f"grasp_fit.py: {splits_path} not found: give a grasp run folder")
    splits = json.load(open(splits_path))
    if "train" not in splits:
        sys.exit(f"grasp_fit.py: {splits_path} has no 'train' list")
    train = set(int(i) for i in splits["train"])
    images = sorted(glob.glob(os.path.join(a.root, "pcd*r.png")))
    if not images:
        sys.exit(f"grasp_fit.py: no pcd*r.png images in {a.root}")
    groups = {"train": [0, 0], "other": [0, 0]}
    misses = []
    for image in images:
        n = int(re.search(r"pcd(\d+)r\.png$", image).group(1))
        out = subprocess.run([a.graspvs, "--threads", "1", "-q", "predict", "--checkpoint", a.run,
                              "--image", image, "--json"], capture_output=True, text=True, check=True).stdout
        rect = json.loads(out)["rect"]
        p = score(a.graspvs, image[: -len("r.png")] + "cpos.txt", [rect["corners"]])[0]
        ok = p["success"]
        g = groups["train" if n in train else "other"]
        g[0] += int(ok)
        g[1] += 1
        if not ok:
            misses.append({"image": os.path.basename(image), "trained_on": n in train,
                           "best_jaccard": round(p["best_jaccard"], 3),
                           "rect": {k: round(rect[k], 1) for k in ("x", "y", "w", "h", "theta_deg")}})
    print(json.dumps({"run": a.run, "train": {"correct": groups["train"][0], "images": groups["train"][1]},
                      "other": {"correct": groups["other"][0], "images": groups["other"][1]},
                      "misses": misses}, indent=1))


if __name__ == "__main__":
    main()
