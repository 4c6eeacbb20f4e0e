"""scripts/grasp_shift.py against graspvs predict and score: its unshifted view is predict's answer,
and a shifted photo's answer is the model's on that photo, moved back."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import cv2
import numpy as np

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SCRIPT = os.path.join(SOURCE, "scripts", "grasp_shift.py")
BINARY = os.environ.get("GRASPVS_BINARY", os.path.join(SOURCE, "build", "graspvs"))
CHECKPOINT = os.environ.get("GRASPVS_TEST_CHECKPOINT", "")
SAMPLE = os.environ.get("GRASPVS_SAMPLE_DIR", os.path.join(SOURCE, "datasets", "cornell-sample"))


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True)


class GraspShift(unittest.TestCase):
    def setUp(self):
        # Never skipped: ctest gives the python_twin fixture's grasp run.
        self.assertTrue(CHECKPOINT, "set GRASPVS_TEST_CHECKPOINT to a grasp run folder")

    def test_the_unshifted_view_is_predicts_answer(self):
        res = run(sys.executable, SCRIPT, CHECKPOINT, "--root", SAMPLE, "--ids", "100,102", "--shifts=-20,0,20",
                  "--graspvs", BINARY)
        self.assertEqual(res.returncode, 0, res.stderr)
        out = json.loads(res.stdout)
        self.assertEqual(out["views"], 18)
        self.assertEqual(sum(out["per_shift"].values()), out["correct"])
        with tempfile.TemporaryDirectory() as tmp:
            for row in out["per_image"]:
                image = os.path.join(SAMPLE, f"pcd{row['id']:04d}r.png")
                p = run(BINARY, "-q", "--threads", "1", "predict", "--checkpoint", CHECKPOINT, "--image", image, "--json")
                self.assertEqual(p.returncode, 0, p.stderr)
                pred = os.path.join(tmp, "p.txt")
                with open(pred, "w") as f:
                    f.writelines(f"{x} {y}\n" for x, y in json.loads(p.stdout)["rect"]["corners"])
                s = run(BINARY, "score", "--gt", os.path.join(SAMPLE, f"pcd{row['id']:04d}cpos.txt"), "--pred", pred, "--json")
                self.assertEqual(s.returncode, 0, s.stderr)
                # Shift (0, 0) is the middle of the 3 x 3 pattern (dy outer, dx inner).
                self.assertEqual(row["pattern"][4], str(int(json.loads(s.stdout)["predictions"][0]["success"])))
                rect = json.loads(p.stdout)["rect"]
                self.assertAlmostEqual(row["centres"][4][0], rect["x"], places=6)
                self.assertAlmostEqual(row["centres"][4][1], rect["y"], places=6)
                # Shift (20, -20), index 2: predict on that photo, moved back by (-20, +20).
                img = cv2.imread(image)
                view = cv2.warpAffine(img, np.float32([[1, 0, 20], [0, 1, -20]]), (img.shape[1], img.shape[0]),
                                      borderMode=cv2.BORDER_REPLICATE)
                shifted = os.path.join(tmp, "s.png")
                cv2.imwrite(shifted, view)
                q = run(BINARY, "-q", "--threads", "1", "predict", "--checkpoint", CHECKPOINT, "--image", shifted, "--json")
                self.assertEqual(q.returncode, 0, q.stderr)
                r = json.loads(q.stdout)["rect"]
                self.assertAlmostEqual(row["centres"][2][0], r["x"] - 20, places=6)
                self.assertAlmostEqual(row["centres"][2][1], r["y"] + 20, places=6)

    def test_a_missing_image_is_named(self):
        res = run(sys.executable, SCRIPT, CHECKPOINT, "--root", SAMPLE, "--ids", "9999", "--graspvs", BINARY)
        self.assertNotEqual(res.returncode, 0)
        self.assertIn("pcd9999r.png not found", res.stderr)
        self.assertEqual(res.stdout, "")


if __name__ == "__main__":
    unittest.main()
