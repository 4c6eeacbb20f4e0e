"""Tests of the Python twin (python/graspvs):

    PYTHONPATH=python /usr/bin/python3 -m unittest discover -s python/tests -p 'test_*.py'

Most need no C++ build: the window rule, the test-time views and their merge, the codec and the
corners against hand-computed numbers; the networks' parameter counts against `graspvs info`'s;
weights files round-trip; check_exports.py on files made here. The end-to-end tests compare
`python -m graspvs.predict --json` with `graspvs predict --json` on the same checkpoint through
`graspvs export --format weights`: they need GRASPVS_BINARY (the graspvs executable) and
GRASPVS_TEST_CHECKPOINT (a grasp checkpoint or run folder; GRASPVS_TEST_HYPOTHESES_CHECKPOINT one with
model.hypotheses 3; GRASPVS_TEST_VS_CHECKPOINT for the VS
one) and are skipped without them, unless GRASPVS_REQUIRE_E2E=1, when they fail (ctest sets it, with
the checkpoints of its fixture tests/python/make_checkpoints.sh).
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

import cv2
import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON_DIR = os.path.dirname(HERE)
REPO = os.path.dirname(PYTHON_DIR)
sys.path.insert(0, PYTHON_DIR)

from graspvs import grasp, nets, vs, weights  # noqa: E402
from graspvs.grasp import GraspRect, InputWindow  # noqa: E402

torch.set_num_threads(1)

# `graspvs info --json` (models/catalog.cc TrainableParameterCounts, default options: 224 input,
# VS at 640x360, correlation +-4 in steps of 2).
CXX_PARAMETERS = {"grasp": 1548369, "vs1": 1549490, "vs2": 2905906, "vs3": 1849886, "vs4": 1657502}

SAMPLE_IMAGE = os.path.join(REPO, "datasets", "cornell-sample", "pcd0100r.png")


def _env(name):
    v = os.environ.get(name, "").strip()
    return v or None


def _subprocess_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = PYTHON_DIR + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _randomise(model: torch.nn.Module, seed: int = 0) -> torch.nn.Module:
    """Non-trivial batch-norm statistics, so that eval mode and the buffers matter."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.copy_(torch.randn(m.running_mean.shape, generator=g) * 0.1)
                m.running_var.copy_(torch.rand(m.running_var.shape, generator=g) + 0.5)
                m.weight.copy_(torch.rand(m.weight.shape, generator=g) + 0.5)
                m.bias.copy_(torch.randn(m.bias.shape, generator=g) * 0.1)
                m.num_batches_tracked.fill_(7)
    return model.eval()


def _small_vs_options():
    return {"width": 160, "height": 128, "dropout": 0.5, "corr_max_displacement": 4, "corr_stride": 2}


def _angle_diff(a, b, period=math.pi):
    d = math.fmod(abs(a - b), period)
    return min(d, period - d)


class WindowTest(unittest.TestCase):
    """serve/window.cc: side = lround(min(W, H) * window / 480), at most min(W, H), centred."""

    def test_cornell_640x480(self):
        self.assertEqual(grasp.centred_window(640, 480), InputWindow(160, 80, 320))

    def test_odd_sizes(self):
        # 389 * 320 / 480 = 259.33 -> 259; (517 - 259) / 2 = 129, (389 - 259) / 2 = 65
        self.assertEqual(grasp.centred_window(517, 389), InputWindow(129, 65, 259))
        # portrait: 301 * 2 / 3 = 200.67 -> 201; (301 - 201) / 2 = 50, (451 - 201) / 2 = 125
        self.assertEqual(grasp.centred_window(301, 451), InputWindow(50, 125, 201))
        # tiny: lround(0.67) = 1, never below 1
        self.assertEqual(grasp.centred_window(1, 1), InputWindow(0, 0, 1))
        # larger than the short side: 1283 x 967 -> lround(644.67) = 645
        self.assertEqual(grasp.centred_window(1283, 967), InputWindow(319, 161, 645))

    def test_lround_halves_away_from_zero(self):
        # window 300: 4 * 300 / 480 = 2.5 -> 3 (std::lround), not 2 (Python's round)
        self.assertEqual(grasp.centred_window(100, 4, window=300), InputWindow(48, 0, 3))
        # capped at the short side: 480 * 600 / 480 = 600 > 480
        self.assertEqual(grasp.centred_window(640, 480, window=600), InputWindow(80, 0, 480))

    def test_window_to_image(self):
        w = InputWindow(160, 80, 320)
        r = grasp.window_to_image(GraspRect(112, 112, 56, 28, 0.3), w, 224)
        for got, want in zip(r, (320.0, 240.0, 80.0, 40.0, 0.3)):
            self.assertAlmostEqual(got, want, places=12)

    def test_cut_window_is_inter_area_of_the_roi(self):
        img = np.random.RandomState(0).randint(0, 256, (389, 517, 3), dtype=np.uint8)
        w = grasp.centred_window(517, 389)
        out = grasp.cut_window(img, w, 224)
        self.assertEqual(out.shape, (224, 224, 3))
        roi = np.ascontiguousarray(img[65:65 + 259, 129:129 + 259])
        np.testing.assert_array_equal(out, cv2.resize(roi, (224, 224), interpolation=cv2.INTER_AREA))
        with self.assertRaises(ValueError):
            grasp.cut_window(img[:, :, 0], w, 224)


class InputTest(unittest.TestCase):
    def test_image_to_input(self):
        bgr = np.array([[[0, 127, 255], [255, 1, 2]]], dtype=np.uint8)  # 1 x 2
        x = grasp.image_to_input(bgr)
        self.assertEqual(x.dtype, np.float32)
        # RGB order, v / 127.5 - 1 in float
        want = np.array([[[255, 127, 0], [2, 1, 255]]], dtype=np.float32) / np.float32(127.5) - np.float32(1)
        np.testing.assert_array_equal(x, want)
        self.assertEqual(x[0, 0, 0], 1.0)
        self.assertEqual(x[0, 0, 2], -1.0)
        t = grasp.inputs_tensor([x, x])
        self.assertEqual(tuple(t.shape), (2, 3, 1, 2))
        self.assertEqual(float(t[1, 0, 0, 1]), float(want[0, 1, 0]))


class GeometryTest(unittest.TestCase):
    def test_corners_round_trip(self):
        r = GraspRect(100.0, 50.0, 40.0, 20.0, 0.7)
        c = grasp.to_corners(r)
        # p1 - p0 = w (cos, sin), p2 - p1 = h (-sin, cos)
        self.assertAlmostEqual(c[1][0] - c[0][0], 40 * math.cos(0.7), places=12)
        self.assertAlmostEqual(c[1][1] - c[0][1], 40 * math.sin(0.7), places=12)
        self.assertAlmostEqual(c[2][0] - c[1][0], -20 * math.sin(0.7), places=12)
        self.assertAlmostEqual(c[2][1] - c[1][1], 20 * math.cos(0.7), places=12)
        for got, want in zip(grasp.from_corners(c), r):
            self.assertAlmostEqual(got, want, places=12)
        # axis-aligned by hand
        c0 = grasp.to_corners(GraspRect(10, 20, 4, 2, 0))
        self.assertEqual(c0, [(8, 19), (12, 19), (12, 21), (8, 21)])

    def test_decode_theta(self):
        r = grasp.decode([0.0, 0.0, 0.5, -0.25, 0.5], "theta", 224)
        for got, want in zip(r, (112.0, 112.0, 56.0, 28.0, math.pi / 4)):
            self.assertAlmostEqual(got, want, places=6)
        r = grasp.decode([-1.0, 1.0, 0.25, 0.125, -1.0], "theta", 224)
        for got, want in zip(r, (0.0, 224.0, 28.0, 14.0, -math.pi / 2)):
            self.assertAlmostEqual(got, want, places=6)

    def test_decode_sincos(self):
        r = grasp.decode([0.5, -0.5, 0.1, 0.2, 0.0, 1.0, ], "sincos", 224)  # cos 2t = 0, sin 2t = 1: 45 deg
        self.assertAlmostEqual(r.x, 168.0, places=5)
        self.assertAlmostEqual(r.y, 56.0, places=5)
        self.assertAlmostEqual(r.theta, math.pi / 4, places=6)
        r = grasp.decode([0, 0, 0.1, 0.2, -1.0, -1e-9], "sincos", 224)  # just below the cut: -90 deg
        self.assertAlmostEqual(r.theta, -math.pi / 2, places=6)
        with self.assertRaises(ValueError):
            grasp.decode([0] * 6, "degrees", 224)

    def test_best_is_the_top_scored_rectangle(self):
        d = 6  # sincos: K = 3 rectangles of 6, then 3 scores
        v = [float(i) for i in range(3 * d)] + [0.1, 2.0, -1.0]
        self.assertEqual(list(grasp.best(v, "sincos", 3)), v[d:2 * d])
        v[-3:] = [0.5, 0.5, 0.2]  # a tie: the first
        self.assertEqual(list(grasp.best(v, "sincos", 3)), v[0:d])
        self.assertEqual(list(grasp.best([1.0, 2, 3, 4, 5], "theta", 1)), [1.0, 2, 3, 4, 5])

    def test_rect_json(self):
        j = grasp.rect_json(GraspRect(10.0, 20.0, 4.0, 2.0, math.pi / 2))
        self.assertEqual(sorted(j), ["corners", "h", "theta_deg", "w", "x", "y"])
        self.assertAlmostEqual(j["theta_deg"], 90.0, places=12)
        self.assertEqual(len(j["corners"]), 4)
        self.assertEqual(grasp.text_line(GraspRect(277.49, 313.05, 40.83, 27.53, math.radians(8.04)), 12.345),
                         "grasp at (277.5, 313.1), opening 40.8 px, plate 27.5 px, 8.0 deg  [12.35 ms]")


def _forward_map(r: GraspRect, A) -> GraspRect:
    """The rectangle r (input pixels) as view A sees it (an exact prediction in view pixels)."""
    return grasp.from_corners([(A[0] * x + A[1] * y + A[2], A[3] * x + A[4] * y + A[5]) for x, y in grasp.to_corners(r)])


class TestTimeViewsTest(unittest.TestCase):
    def test_views_and_maps(self):
        win = np.random.RandomState(1).randint(0, 256, (224, 224, 3), dtype=np.uint8)
        views, maps = grasp.test_time_views(win, 8, True)
        self.assertEqual(len(views), 16)
        self.assertIs(views[0], win)  # the input as is, first
        np.testing.assert_allclose(maps[0], (1, 0, 0, 0, 1, 0), atol=1e-12)
        c = 111.5
        # view 2 of 8: a quarter turn, view = R (p - c) + c with R = [cos a, sin a; -sin a, cos a]
        np.testing.assert_allclose(maps[2], (0, 1, 0, -1, 0, 2 * c), atol=1e-12)
        # view 8: the mirror, p.x -> 2c - p.x
        np.testing.assert_allclose(maps[8], (-1, 0, 2 * c, 0, 1, 0), atol=1e-12)
        # a quarter turn of the pixels is exact under INTER_LINEAR: view(x', y') = input(A^-1 (x', y'))
        y, x = 40, 170  # input pixel (x, y) goes to (A0 x + A1 y + A2, A3 x + A4 y + A5) = (40, 53)
        np.testing.assert_array_equal(views[2][int(round(-x + 2 * c)), y], win[y, x])
        np.testing.assert_array_equal(views[8][y, int(round(2 * c - x))], win[y, x])
        one, m1 = grasp.test_time_views(win, 1, False)
        self.assertEqual(len(one), 1)
        with self.assertRaises(ValueError):
            grasp.test_time_views(win, 0, False)

    def test_merge_of_exact_predictions_is_the_rectangle(self):
        win = np.zeros((224, 224, 3), dtype=np.uint8)
        for rotations, mirror in ((8, True), (3, False), (1, True), (5, True)):
            for r in (GraspRect(90.25, 130.5, 47.0, 21.5, 0.4), GraspRect(112, 112, 30, 60, -1.5)):
                _, maps = grasp.test_time_views(win, rotations, mirror)
                preds = [_forward_map(r, A) for A in maps]
                m = grasp.merge_test_time_views(preds, maps)
                for k in range(4):
                    self.assertAlmostEqual(m[k], r[k], delta=1e-9, msg="%s %d %d" % (r, rotations, mirror))
                self.assertLess(_angle_diff(m.theta, r.theta), 1e-9)

    def test_merge_means(self):
        maps = [(1, 0, 0, 0, 1, 0)] * 2
        m = grasp.merge_test_time_views([GraspRect(0, 0, 10, 4, math.radians(80)),
                                         GraspRect(2, 4, 20, 6, math.radians(-80))], maps)
        self.assertAlmostEqual(m.x, 1)
        self.assertAlmostEqual(m.y, 2)
        self.assertAlmostEqual(m.w, 15)
        self.assertAlmostEqual(m.h, 5)
        self.assertAlmostEqual(abs(m.theta), math.pi / 2)  # the doubled-angle mean: 90, not 0
        with self.assertRaises(ValueError):
            grasp.merge_test_time_views([], [])


class NetsTest(unittest.TestCase):
    def test_trainable_parameters_as_cxx(self):
        got = {"grasp": nets.count_trainable(nets.build_model("grasp_cnn"))}
        for m in nets.VS_MODELS:
            got[m] = nets.count_trainable(nets.build_model(m))
        self.assertEqual(got, CXX_PARAMETERS)

    @unittest.skipUnless(_env("GRASPVS_BINARY") and os.access(_env("GRASPVS_BINARY") or "", os.X_OK),
                         "GRASPVS_BINARY not set: graspvs info not run")
    def test_trainable_parameters_as_graspvs_info(self):
        out = subprocess.run([_env("GRASPVS_BINARY"), "-q", "info", "--json"], capture_output=True, text=True,
                             timeout=120, check=True).stdout
        self.assertEqual(json.loads(out)["models"], CXX_PARAMETERS)

    def test_state_dict_names(self):
        names = {m: set(nets.build_model(m).state_dict()) for m in nets.GRASP_MODELS + nets.VS_MODELS}
        for n in ("trunk.conv1.weight", "trunk.bn1.running_mean", "trunk.bn1.num_batches_tracked", "trunk.conv4.bias",
                  "head.fc1.weight", "head.fc2.bias", "head.out.bias"):
            self.assertIn(n, names["grasp_cnn"])
            self.assertIn(n, names["vs1"])
        for n in ("encoder.conv1.weight", "encoder.bn3.running_var", "linear.conv4.weight", "linear.head.fc1.weight",
                  "angular.head.out.bias"):
            self.assertIn(n, names["vs2"])
        self.assertFalse(any(n.startswith("encoder.conv4") for n in names["vs2"]))
        for m in ("vs3", "vs4"):
            for n in ("encoder_desired.conv1.weight", "encoder_current.bn2.num_batches_tracked", "decoder.conv4.weight",
                      "decoder.head.out.bias"):
                self.assertIn(n, names[m])
        self.assertEqual(names["vs3"] - names["vs4"], set())  # Model 4's correlation has no state
        self.assertEqual(len(names["grasp_cnn"]), 29)
        bn = nets.build_model("grasp_cnn").trunk.bn1
        self.assertEqual((bn.eps, bn.momentum), (1e-5, 0.1))

    def test_output_shapes_and_script(self):
        x = torch.rand(2, 3, 224, 224) * 2 - 1
        for angle, k, dims in (("theta", 1, 5), ("sincos", 1, 6), ("sincos", 4, 28)):
            m = _randomise(nets.GraspNet(angle=angle, hypotheses=k))
            with torch.no_grad():
                y = m(x)
                self.assertEqual(tuple(y.shape), (2, dims))
                torch.testing.assert_close(torch.jit.script(m)(x), y)
        o = _small_vs_options()
        d, c = torch.rand(1, 3, o["height"], o["width"]), torch.rand(1, 3, o["height"], o["width"])
        for name in nets.VS_MODELS:
            m = _randomise(nets.build_model(name, o))
            with torch.no_grad():
                y = m(d, c)
                self.assertEqual(tuple(y.shape), (1, 6))
                torch.testing.assert_close(torch.jit.script(m)(d, c), y)

    def test_correlation_by_hand(self):
        corr = nets.Correlation(2, 2)  # displacements -2, 0, 2: 9 channels
        f1, f2 = torch.randn(1, 4, 5, 6), torch.randn(1, 4, 5, 6)
        out = corr(f1, f2)
        self.assertEqual(tuple(out.shape), (1, 9, 5, 6))
        k = 0
        for dy in (-2, 0, 2):
            for dx in (-2, 0, 2):  # dy-major
                for y in range(5):
                    for x in range(6):
                        want = 0.0
                        if 0 <= y + dy < 5 and 0 <= x + dx < 6:
                            want = float((f1[0, :, y, x] * f2[0, :, y + dy, x + dx]).mean())
                        self.assertAlmostEqual(float(out[0, k, y, x]), want, places=5)
                k += 1

    def test_build_rejects(self):
        with self.assertRaises(ValueError):
            nets.build_model("vs5")
        with self.assertRaises(ValueError):
            nets.build_model("vs1", {"width": 64, "height": 64})
        with self.assertRaises(ValueError):
            nets.build_model("vs4", {"corr_max_displacement": 3, "corr_stride": 2})
        with self.assertRaises(ValueError):
            nets.build_model("vs2", {"fine_grid": True})
        fine = nets.build_model("vs1", {"width": 64, "height": 64, "fine_grid": True})  # no pool after conv3
        self.assertEqual(fine.head.fc1.in_features, 128 * 1 * 1)
        with self.assertRaises(ValueError):
            nets.build_model("grasp_cnn", {"angle": "degrees"})


class WeightsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_round_trip(self):
        cases = [("grasp_cnn", {"angle": "sincos"}), ("grasp_cnn", {"angle": "theta"})]
        cases += [(m, _small_vs_options()) for m in nets.VS_MODELS]
        cases += [("vs1", dict(_small_vs_options(), fine_grid=True))]
        for i, (name, opts) in enumerate(cases):
            torch.manual_seed(i)
            src = _randomise(nets.build_model(name, opts), seed=i)
            meta = weights.make_meta(name, opts, rotations=8, mirror=True)
            path = os.path.join(self.dir, "%s_%d.weights.pt" % (name, i))
            weights.save(path, src, meta)
            model, got_meta = weights.load(path)
            self.assertFalse(model.training)
            self.assertEqual(got_meta, meta)
            a, b = src.state_dict(), model.state_dict()
            self.assertEqual(list(a), list(b))
            for k in a:
                self.assertTrue(torch.equal(a[k], b[k]), k)
            shapes = [tuple(t["shape"]) for t in meta["inputs"]]
            inputs = [torch.rand(*s) * 2 - 1 for s in shapes]
            with torch.no_grad():
                self.assertTrue(torch.equal(src(*inputs), model(*inputs)))

    def test_not_a_weights_file(self):
        missing = os.path.join(self.dir, "none.pt")
        with self.assertRaises(FileNotFoundError) as e:
            weights.load(missing)
        self.assertIn(missing, str(e.exception))
        junk = os.path.join(self.dir, "junk.pt")
        with open(junk, "wb") as f:
            f.write(b"\x00not a torch file at all" * 10)
        other = os.path.join(self.dir, "other.pt")
        torch.save({"format": "something-else", "state_dict": {}, "meta": {}}, other)
        plain = os.path.join(self.dir, "plain.pt")
        torch.save(nets.GraspNet().state_dict(), plain)
        script = os.path.join(self.dir, "script.pt")
        torch.jit.save(torch.jit.script(nets.GraspNet().eval()), script)
        wrong = os.path.join(self.dir, "wrong.pt")
        meta = weights.make_meta("vs1", _small_vs_options())
        torch.save(weights.make_weights(nets.GraspNet(), meta), wrong)  # grasp weights, VS meta
        for path in (junk, other, plain, script, wrong):
            with self.assertRaises(ValueError, msg=path) as e:
                weights.load(path)
            self.assertIn(path, str(e.exception))

    def test_strict(self):
        path = os.path.join(self.dir, "extra.pt")
        d = weights.make_weights(nets.GraspNet(), weights.make_meta("grasp_cnn"))
        d["state_dict"]["head.extra"] = torch.zeros(1)
        torch.save(d, path)
        with self.assertRaises(ValueError) as e:
            weights.load(path)
        self.assertIn("head.extra", str(e.exception))
        del d["state_dict"]["head.extra"]
        del d["state_dict"]["trunk.bn1.num_batches_tracked"]
        torch.save(d, path)
        with self.assertRaises(ValueError):
            weights.load(path)


class PipelineTest(unittest.TestCase):
    """The twin's predict and velocity on untrained weights: shapes, views, errors."""

    def test_predict_grasp(self):
        torch.manual_seed(0)
        model = _randomise(nets.GraspNet(angle="sincos"))
        img = np.random.RandomState(2).randint(0, 256, (389, 517, 3), dtype=np.uint8)
        for rotations, mirror in ((1, False), (4, True)):
            meta = weights.make_meta("grasp_cnn", {"angle": "sincos"}, rotations=rotations, mirror=mirror)
            r = grasp.predict(model, meta, img)
            self.assertEqual(sorted(r), ["corners", "h", "theta_deg", "w", "x", "y"])
            self.assertTrue(all(math.isfinite(r[k]) for k in ("x", "y", "w", "h", "theta_deg")))
        # one view: the window's single input, the raw output decoded and mapped to the image
        meta = weights.make_meta("grasp_cnn", {"angle": "sincos"})
        w = grasp.centred_window(517, 389)
        x = grasp.inputs_tensor([grasp.image_to_input(grasp.cut_window(img, w, 224))])
        with torch.no_grad():
            raw = model(x)[0].tolist()
        want = grasp.window_to_image(grasp.decode(raw, "sincos", 224), w, 224)
        got = grasp.predict_rect(model, meta, img)
        for a, b in zip(got, want):
            self.assertAlmostEqual(a, b, places=9)
        with self.assertRaises(ValueError):
            grasp.predict(model, meta, img[:, :, :1])
        with self.assertRaises(ValueError):
            grasp.predict(model, weights.make_meta("vs1"), img)

    def test_velocity(self):
        o = _small_vs_options()
        model = _randomise(nets.build_model("vs3", o))
        meta = weights.make_meta("vs3", o, linear_scale=100.0, angular_scale=50.0)
        rs = np.random.RandomState(3)
        d = rs.randint(0, 256, (360, 640, 3), dtype=np.uint8)
        c = rs.randint(0, 256, (o["height"], o["width"], 3), dtype=np.uint8)
        v = vs.velocity(model, meta, d, c)
        self.assertEqual(len(v), 6)
        dt = grasp.inputs_tensor([grasp.image_to_input(cv2.resize(d, (o["width"], o["height"]),
                                                                  interpolation=cv2.INTER_AREA))])
        ct = grasp.inputs_tensor([grasp.image_to_input(c)])  # the model's size already: no resize
        with torch.no_grad():
            raw = model(dt, ct)[0].tolist()
        for a in range(6):
            self.assertAlmostEqual(v[a], raw[a] / (100.0 if a < 3 else 50.0), places=12)
        with self.assertRaises(ValueError):
            vs.velocity(model, weights.make_meta("grasp_cnn"), d, c)


class PredictCliTest(unittest.TestCase):
    def _run(self, *args):
        return subprocess.run([sys.executable, "-m", "graspvs.predict"] + list(args), capture_output=True,
                              text=True, env=_subprocess_env(), timeout=300)

    def test_cli(self):
        with tempfile.TemporaryDirectory() as tmp:
            torch.manual_seed(0)
            path = os.path.join(tmp, "g.weights.pt")
            weights.save(path, _randomise(nets.GraspNet(angle="sincos")),
                         weights.make_meta("grasp_cnn", {"angle": "sincos"}, rotations=2, mirror=True))
            img = os.path.join(tmp, "img.png")
            cv2.imwrite(img, np.random.RandomState(4).randint(0, 256, (480, 640, 3), dtype=np.uint8))
            p = self._run("--weights", path, "--image", img, "--json", "--threads", "1")
            self.assertEqual(p.returncode, 0, p.stderr)
            j = json.loads(p.stdout)
            self.assertEqual(sorted(j), ["ms", "rect"])
            self.assertEqual(p.stdout.strip(), json.dumps(j, sort_keys=True, separators=(",", ":")))
            p = self._run("--weights", path, "--image", img, "--threads", "1")
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertRegex(p.stdout, r"^grasp at \(-?\d+\.\d, -?\d+\.\d\), opening \d+\.\d px, plate \d+\.\d px, "
                                       r"-?\d+\.\d deg  \[\d+\.\d\d ms\]\n$")
            for args in (("--weights", path, "--image", os.path.join(tmp, "none.png")),
                         ("--weights", os.path.join(tmp, "none.pt"), "--image", img),
                         ("--weights", img, "--image", img)):
                p = self._run(*args)
                self.assertEqual(p.returncode, 1, args)
                self.assertEqual(p.stdout, "")
                self.assertIn("none" if "none" in " ".join(args) else img, p.stderr)


class CheckExportsTest(unittest.TestCase):
    """check_exports.py on files made here (TorchScript by torch.jit.script of the twin)."""

    def _make(self, directory, name, opts):
        torch.manual_seed(5)
        model = _randomise(nets.build_model(name, opts), seed=5)
        meta = weights.make_meta(name, opts)
        weights.save(os.path.join(directory, name + ".weights.pt"), model, meta)
        torch.jit.save(torch.jit.script(model), os.path.join(directory, name + ".torchscript.pt"))
        inputs = [torch.rand(*t["shape"]) * 2 - 1 for t in meta["inputs"]]
        with torch.no_grad():
            out = model(*inputs)
        torch.save({"inputs": inputs, "output": out}, os.path.join(directory, name + ".io.pt"))

    def _check(self, directory):
        p = subprocess.run([sys.executable, os.path.join(HERE, "check_exports.py"), directory], capture_output=True,
                           text=True, timeout=300)
        return p.returncode, json.loads(p.stdout.strip().splitlines()[-1]), p.stderr

    def test_check_exports(self):
        with tempfile.TemporaryDirectory() as tmp:
            rc, j, err = self._check(tmp)
            self.assertEqual((rc, j["models"]), (1, {}), err)
            self._make(tmp, "grasp_cnn", {"angle": "sincos"})
            self._make(tmp, "vs4", _small_vs_options())
            rc, j, err = self._check(tmp)
            self.assertEqual(rc, 0, err)
            self.assertEqual(sorted(j["models"]), ["grasp_cnn", "vs4"])
            self.assertEqual(j["tolerance"], 1e-4)
            for e in j["models"].values():
                self.assertLessEqual(e["twin"], 1e-4)
                self.assertLessEqual(e["torchscript"], 1e-4)
            io = os.path.join(tmp, "vs4.io.pt")
            d = torch.load(io)
            d["output"] = d["output"] + 1e-3
            torch.save(d, io)
            rc, j, err = self._check(tmp)
            self.assertEqual(rc, 1)
            self.assertGreater(j["models"]["vs4"]["twin"], 1e-4)
            os.remove(os.path.join(tmp, "grasp_cnn.torchscript.pt"))
            rc, j, err = self._check(tmp)
            self.assertEqual(rc, 1)
            self.assertIn("grasp_cnn.torchscript.pt", j["models"]["grasp_cnn"]["error"])


def _e2e_requirements(checkpoint_var):
    """(binary, checkpoint) or the reason the end-to-end test cannot run."""
    binary, checkpoint = _env("GRASPVS_BINARY"), _env(checkpoint_var)
    if not binary or not checkpoint:
        return None, "GRASPVS_BINARY and %s must be set (the graspvs executable and a checkpoint or run folder)" % (
            checkpoint_var,)
    if not os.access(binary, os.X_OK):
        return None, "GRASPVS_BINARY=%s is not an executable" % binary
    if not os.path.exists(checkpoint):
        return None, "%s=%s does not exist" % (checkpoint_var, checkpoint)
    # An unknown subcommand's --help prints the main help (exit 0): look for export's own flag.
    p = subprocess.run([binary, "export", "--help"], capture_output=True, text=True, timeout=60)
    if p.returncode != 0 or "--format" not in p.stdout:
        return None, "%s has no export command (graspvs export --format weights)" % binary
    return (binary, checkpoint), None


class EndToEndTest(unittest.TestCase):
    """The C++ export, then `python -m graspvs.predict --json` against `graspvs predict --json`."""

    def _require(self, checkpoint_var, required):
        ok, why = _e2e_requirements(checkpoint_var)
        if ok is None:
            if required:
                self.fail("GRASPVS_REQUIRE_E2E=1 but the end-to-end test cannot run: " + why)
            self.skipTest(why)
        return ok

    def _export(self, binary, checkpoint, out):
        p = subprocess.run([binary, "-q", "--threads", "1", "export", "--checkpoint", checkpoint, "--format", "weights",
                            "--out", out], capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)

    def test_predict_matches_graspvs(self):
        self._predict_matches_graspvs("GRASPVS_TEST_CHECKPOINT")

    def test_predict_with_hypotheses_matches_graspvs(self):
        self._predict_matches_graspvs("GRASPVS_TEST_HYPOTHESES_CHECKPOINT", hypotheses=3)

    def _predict_matches_graspvs(self, checkpoint_var, hypotheses=1):
        binary, checkpoint = self._require(checkpoint_var, _env("GRASPVS_REQUIRE_E2E") == "1")
        with tempfile.TemporaryDirectory() as tmp:
            w = os.path.join(tmp, "grasp.weights.pt")
            self._export(binary, checkpoint, w)
            model, meta = weights.load(w)
            self.assertEqual(meta["kind"], "grasp")
            self.assertEqual(meta["output"]["hypotheses"], hypotheses)
            self.assertEqual(meta["normalisation"]["channels"], "RGB")
            self.assertAlmostEqual(meta["normalisation"]["scale"] * 127.5, 1.0, places=12)
            src = cv2.imread(SAMPLE_IMAGE) if os.path.isfile(SAMPLE_IMAGE) else \
                np.random.RandomState(6).randint(0, 256, (480, 640, 3), dtype=np.uint8)
            images = {"cornell.png": src, "odd_517x389.png": cv2.resize(src, (517, 389), interpolation=cv2.INTER_AREA),
                      "portrait_301x451.png": cv2.resize(src[:, 100:500], (301, 451), interpolation=cv2.INTER_AREA)}
            for name, im in images.items():
                path = os.path.join(tmp, name)
                cv2.imwrite(path, im)
                cxx = subprocess.run([binary, "-q", "--threads", "1", "predict", "--checkpoint", checkpoint, "--image",
                                      path, "--json"], capture_output=True, text=True, timeout=300)
                self.assertEqual(cxx.returncode, 0, cxx.stderr)
                py = subprocess.run([sys.executable, "-m", "graspvs.predict", "--threads", "1", "--weights", w,
                                     "--image", path, "--json"], capture_output=True, text=True,
                                    env=_subprocess_env(), timeout=300)
                self.assertEqual(py.returncode, 0, py.stderr)
                a, b = json.loads(cxx.stdout), json.loads(py.stdout)
                self.assertEqual(sorted(a), sorted(b))
                self.assertEqual(sorted(a["rect"]), sorted(b["rect"]))
                for k in ("x", "y", "w", "h"):
                    self.assertAlmostEqual(a["rect"][k], b["rect"][k], delta=1e-3, msg="%s %s" % (name, k))
                self.assertLess(_angle_diff(a["rect"]["theta_deg"], b["rect"]["theta_deg"], 180.0), 1e-3, name)
                for p, q in zip(a["rect"]["corners"], b["rect"]["corners"]):
                    self.assertAlmostEqual(p[0], q[0], delta=1e-3, msg=name)
                    self.assertAlmostEqual(p[1], q[1], delta=1e-3, msg=name)
                # the text line too, but for its own time
                cxx = subprocess.run([binary, "-q", "--threads", "1", "predict", "--checkpoint", checkpoint, "--image",
                                      path], capture_output=True, text=True, timeout=300)
                py = subprocess.run([sys.executable, "-m", "graspvs.predict", "--threads", "1", "--weights", w,
                                     "--image", path], capture_output=True, text=True, env=_subprocess_env(),
                                    timeout=300)
                # the words equal, each number to its last printed digit (a value on a rounding
                # boundary, 1.45 deg, may print either way from numbers 1e-4 apart)
                num = r"-?\d+(?:\.\d+)?"
                a_line, b_line = cxx.stdout.split("[")[0], py.stdout.split("[")[0]
                self.assertEqual(re.sub(num, "#", a_line), re.sub(num, "#", b_line), name)
                for u, v in zip(re.findall(num, a_line), re.findall(num, b_line)):
                    digits = len(u.split(".")[1]) if "." in u else 0
                    self.assertLessEqual(abs(float(u) - float(v)), 10.0 ** -digits + 1e-9, "%s: %s" % (name, a_line))

    def test_velocity_matches_graspvs(self):
        binary, checkpoint = self._require("GRASPVS_TEST_VS_CHECKPOINT", _env("GRASPVS_REQUIRE_E2E") == "1")
        with tempfile.TemporaryDirectory() as tmp:
            w = os.path.join(tmp, "vs.weights.pt")
            self._export(binary, checkpoint, w)
            model, meta = weights.load(w)
            self.assertEqual(meta["kind"], "vs")
            rs = np.random.RandomState(7)
            src = cv2.imread(SAMPLE_IMAGE) if os.path.isfile(SAMPLE_IMAGE) else \
                rs.randint(0, 256, (480, 640, 3), dtype=np.uint8)
            desired = cv2.resize(src, (640, 360), interpolation=cv2.INTER_AREA)
            frames = [cv2.warpAffine(desired, np.float64([[1, 0, dx], [0, 1, dy]]), (640, 360),
                                     borderMode=cv2.BORDER_REPLICATE) for dx, dy in ((12, -5), (-20, 9))]
            cv2.imwrite(os.path.join(tmp, "desired.png"), desired)
            for i, f in enumerate(frames):
                cv2.imwrite(os.path.join(tmp, "frame%04d.png" % (i + 1)), f)
            p = subprocess.run([binary, "-q", "--threads", "1", "servo-stream", "--vs-checkpoint", checkpoint,
                                "--desired", os.path.join(tmp, "desired.png"), "--video",
                                os.path.join(tmp, "frame0001.png")], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            lines = [json.loads(s) for s in p.stdout.splitlines() if s.startswith('{"frame"')]
            self.assertEqual(len(lines), len(frames))
            for line, f in zip(lines, frames):
                got = vs.velocity(model, meta, desired, f)
                for a in range(6):
                    self.assertAlmostEqual(got[a], line["v"][a], delta=1e-5)


if __name__ == "__main__":
    unittest.main()
