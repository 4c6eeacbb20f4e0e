"""scripts/grasp_rule_slack.py against the Jaccard worked out by hand: one labelled rectangle,
one prediction off its centre along the plate, every scaled pair's success from the exact
overlap of two aligned boxes."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SCRIPT = os.path.join(SOURCE, "scripts", "grasp_rule_slack.py")
BINARY = os.environ.get("GRASPVS_BINARY", os.path.join(SOURCE, "build", "graspvs"))
SCALES = [0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.5]

# The label: opening w = 60 along x, plate h = 30, centre (130, 115), theta 0.
LABEL = [(100, 100), (160, 100), (160, 130), (100, 130)]
PRED = {"x": 130.0, "y": 132.0, "w": 66.0, "h": 27.0, "theta_deg": 0.0}  # 17 px off along h


def jaccard(sw, sh):
    w, h = PRED["w"] * sw, PRED["h"] * sh
    ox = min(60.0, w)  # both centred at x = 130
    oy = max(0.0, min(130.0, PRED["y"] + h / 2) - max(100.0, PRED["y"] - h / 2))
    inter = ox * oy
    return inter / (60.0 * 30.0 + w * h - inter)


class GraspRuleSlack(unittest.TestCase):
    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args, "--graspvs", BINARY], capture_output=True, text=True)

    def test_rescaled_rectangles_follow_the_exact_jaccard(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = os.path.join(tmp, "root")
            os.makedirs(root)
            with open(os.path.join(root, "pcd0001cpos.txt"), "w") as f:
                f.writelines(f"{x} {y}\n" for x, y in LABEL)
            cv = os.path.join(tmp, "cv")
            os.makedirs(os.path.join(cv, "fold_0"))
            ok = jaccard(1, 1) > 0.25
            with open(os.path.join(cv, "fold_0", "score.json"), "w") as f:
                json.dump({"per_image": [{"id": 1, "rect": PRED, "success": ok}]}, f)
            res = self.run_script(cv, "--root", root)
            self.assertEqual(res.returncode, 0, res.stderr)
            out = json.loads(res.stdout)
            self.assertEqual(out["scales"], SCALES)
            row = out["runs"][0]
            self.assertEqual(row["images"], 1)
            self.assertAlmostEqual(row["w_ratio"], 1.1, places=9)
            self.assertAlmostEqual(row["h_ratio"], 0.9, places=9)
            expected = [[int(jaccard(sw, sh) > 0.25) for sh in SCALES] for sw in SCALES]
            # No pair sits on the threshold, and the rule's answer changes across the grid.
            self.assertTrue(all(abs(jaccard(sw, sh) - 0.25) > 1e-4 for sw in SCALES for sh in SCALES))
            self.assertIn(0, sum(expected, []))
            self.assertIn(1, sum(expected, []))
            self.assertEqual(row["correct"], expected)

    def test_a_folder_without_scores_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            res = self.run_script(tmp)
            self.assertNotEqual(res.returncode, 0)
            self.assertIn("no fold_*/score.json", res.stderr)
            self.assertEqual(res.stdout, "")


if __name__ == "__main__":
    unittest.main()
