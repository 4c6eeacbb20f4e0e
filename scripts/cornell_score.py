"""The Cornell rule for the analysis scripts, through `graspvs score` (the one metric): no second
Jaccard in Python."""
import json
import os
import subprocess
import tempfile


def score(graspvs, gt, rects):
    """`graspvs score`'s predictions ({"best_jaccard", "success"}) for rects, each four (x, y)
    corners in the CGD order, against the labels in gt (a pcd*cpos.txt)."""
    with tempfile.TemporaryDirectory() as tmp:
        pred = os.path.join(tmp, "pred.txt")
        with open(pred, "w") as f:
            for corners in rects:
                for x, y in corners:
                    f.write(f"{x:.6f} {y:.6f}\n")
        res = subprocess.run([graspvs, "-q", "score", "--gt", gt, "--pred", pred, "--json"],
                             capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"graspvs score failed on {gt}: {res.stderr.strip()}")
    return json.loads(res.stdout)["predictions"]
