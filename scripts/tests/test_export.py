#!/usr/bin/python3
"""Self-test of the Python model side: checkpoint -> bundle -> reference outputs.

    /usr/bin/python3 scripts/tests/test_export.py [-v]      (or scripts/test_export.sh)

Builds small random checkpoints the way the authors save them (make_authors_checkpoint.py),
converts them in fresh processes (export_gnm.py, which has never seen the authors' classes),
and checks the bundle, the weights (PyTorch answers of the authors'-style module equal those of
gnm_tools.model.GNM after conversion), OpenCV parity, the preprocessing spec, the project checkpoint
format, and the exit codes and messages for bad input. About 40 s on 2 cores.
"""

import contextlib
import io
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
PYTHON = sys.executable or "/usr/bin/python3"
sys.path.insert(0, SCRIPTS)


def run(*args):
    """python3 ARGS (a script of scripts/ and its arguments, or -m MODULE) in scripts/, in a
    fresh interpreter; returns (rc, stdout, stderr)."""
    proc = subprocess.run([PYTHON, *map(str, args)], capture_output=True, text=True, cwd=SCRIPTS,
                          timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


class ExportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="gnm_test_export.")
        cls.dir = cls.tmp.name
        cls.dar = os.path.join(cls.dir, "dar.pth")
        cls.vint = os.path.join(cls.dir, "vint.pth")
        rc, out, err = run("make_authors_checkpoint.py", "--out", cls.dar, "--data-parallel",
                           "--seed", "3", "--probe-out", os.path.join(cls.dir, "dar.npz"))
        assert rc == 0, err
        rc, out, err = run("make_authors_checkpoint.py", "--out", cls.vint, "--style",
                           "visualnav-transformer", "--seed", "4", "--context-size", "3",
                           "--len-traj-pred", "8", "--probe-out",
                           os.path.join(cls.dir, "vint.npz"))
        assert rc == 0, err
        cls.images = os.path.join(cls.dir, "images")
        rc, out, err = run("make_test_images.py", cls.images)
        assert rc == 0, err

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)

    def export(self, ckpt, name, *extra, fresh=False):
        """export_gnm.py in a fresh interpreter, or (faster) its main() in this one, which
        never imported make_authors_checkpoint's stand-in modules either."""
        args = [ckpt, "--out", self.path(name), *extra]
        if fresh:
            return run("export_gnm.py", *args)
        from gnm_tools import export
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = export.main([str(a) for a in args])
        return rc, out.getvalue(), err.getvalue()

    def load_yaml(self, path):
        with open(path) as f:
            return yaml.safe_load(f)

    # -- the authors' format --------------------------------------------------------------

    def test_plain_torch_load_needs_the_authors_package(self):
        code = f"import torch; torch.load({self.dar!r}, map_location='cpu')"
        proc = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("No module named 'gnm_train'", proc.stderr)

    def test_weights_survive_conversion(self):
        import torch
        from gnm_tools import checkpoint as gnm_checkpoint
        for ckpt, probe, k, length in ((self.dar, "dar.npz", 5, 5), (self.vint, "vint.npz", 3, 8)):
            loaded = gnm_checkpoint.load_checkpoint(ckpt)
            self.assertEqual(loaded.config["context_size"], k)
            self.assertEqual(loaded.config["len_traj_pred"], length)
            p = np.load(self.path(probe))
            with torch.no_grad():
                dist, action = loaded.model(torch.from_numpy(p["obs"]),
                                            torch.from_numpy(p["goal"]))
            # same weights, same ops; only float32 summation order (thread count) differs
            self.assertLess(np.abs(dist.numpy() - p["dist"]).max(), 5e-5)
            self.assertLess(np.abs(action.numpy() - p["action"]).max(), 5e-5)
            self.assertGreater(p["dist"].std(), 1e-3, "fixture outputs should vary")
        self.assertTrue(gnm_checkpoint.load_checkpoint(self.dar).data_parallel)
        self.assertEqual(gnm_checkpoint.load_checkpoint(self.vint).source_class,
                         "vint_train.models.gnm.gnm.GNM")

    def test_export_drive_any_robot(self):
        rc, out, err = self.export(self.dar, "dar", fresh=True)
        self.assertEqual(rc, 0, err)
        meta = self.load_yaml(self.path("dar.yaml"))
        self.assertEqual(meta["format_version"], 1)
        self.assertEqual(meta["architecture"], "gnm")
        self.assertEqual(meta["preprocess"], "resize_bilinear")   # auto for gnm_train
        self.assertEqual(meta["image_size"], [85, 64])
        self.assertIs(meta["graph_does_cumsum"], False)
        self.assertIs(meta["graph_normalises_angle"], False)
        self.assertEqual(meta["onnx"]["obs_encoder"]["inputs"]["obs_img"], [-1, 18, 64, 85])
        self.assertEqual(meta["onnx"]["goal_predictor"]["inputs"],
                         {"goal_img": [-1, 21, 64, 85], "obs_encoding_in": [-1, 128]})
        self.assertEqual(meta["onnx"]["goal_predictor"]["outputs"],
                         {"dist": [-1, 1], "action_raw": [-1, 20]})
        self.assertTrue(meta["training"]["data_parallel"])
        self.assertEqual(meta["training"]["epoch"], 7)
        self.assertIn("avg_eval_loss", meta["training"])
        for key, value in meta["export"]["max_abs_error"].items():
            self.assertLessEqual(value, 1e-4, key)
        for graph in meta["onnx"].values():
            self.assertTrue(os.path.isfile(self.path(graph["file"])))
        import onnx
        ops = {n.op_type for n in onnx.load(self.path("dar.goal.onnx")).graph.node}
        self.assertFalse(ops & {"CumSum", "ReduceL2", "Identity", "Reshape"}, ops)

    def test_export_visualnav_and_reference_outputs(self):
        rc, out, err = self.export(self.vint, "vint", "--image-size", "96x72",
                                   "--metric-waypoint-spacing", "0.25")
        self.assertEqual(rc, 0, err)
        meta = self.load_yaml(self.path("vint.yaml"))
        self.assertEqual(meta["preprocess"], "crop_4_3_bicubic")
        self.assertEqual(meta["context_size"], 3)
        self.assertEqual(meta["len_traj_pred"], 8)
        self.assertEqual(meta["image_size"], [96, 72])
        self.assertEqual(meta["onnx"]["obs_encoder"]["inputs"]["obs_img"], [-1, 12, 72, 96])
        self.assertEqual(meta["training"]["metric_waypoint_spacing"], 0.25)
        self.assertIn("avg_total_test_loss", meta["training"])

        img = lambda n: os.path.join(self.images, n)  # noqa: E731
        ref = self.path("ref/vint_ref.yaml")
        rc, out, err = run("reference_outputs.py", self.path("vint.yaml"), "--checkpoint",
                           self.vint, "--context", *[img(f"frame_0{i}.png") for i in range(4)],
                           "--goal", img("frame_05.png"), img("wide_1280x720.jpg"),
                           img("narrow_100x90.png"), img("square_100x100.png"),
                           img("portrait_90x120.png"), img("odd_171x128.png"), "--out", ref)
        self.assertEqual(rc, 0, err)
        rec = self.load_yaml(ref)
        self.assertEqual(len(rec["results"]), 6)
        for key, value in rec["checks"]["opencv_vs_torch"].items():
            self.assertLessEqual(value, 1e-4, key)
        base = os.path.dirname(ref)
        way = np.fromfile(os.path.join(base, rec["tensors"]["waypoints"]["file"]), "<f4")
        self.assertEqual(rec["tensors"]["waypoints"]["shape"], [6, 8, 4])
        way = way.reshape(6, 8, 4)
        self.assertTrue(np.allclose(way, np.array([r["waypoints"] for r in rec["results"]]),
                                    atol=0, rtol=0))
        self.assertTrue(np.allclose(np.linalg.norm(way[:, :, 2:], axis=2), 1, atol=1e-6))
        goal_img = np.fromfile(os.path.join(base, rec["tensors"]["goal_img"]["file"]), "<f4")
        self.assertEqual(goal_img.size, 6 * 15 * 72 * 96)
        u8 = np.fromfile(os.path.join(base, rec["tensors"]["goal1_resized"]["file"]), np.uint8)
        self.assertEqual(rec["tensors"]["goal1_resized"]["shape"], [72, 96, 3])
        from gnm_tools import preprocess as P
        frame = np.fromfile(os.path.join(base, rec["tensors"]["goal1"]["file"]), "<f4")
        mean = np.asarray(P.IMAGENET_MEAN, np.float32)[:, None, None]
        std = np.asarray(P.IMAGENET_STD, np.float32)[:, None, None]
        again = (u8.reshape(72, 96, 3).transpose(2, 0, 1).astype(np.float32) / np.float32(255)
                 - mean) / std
        self.assertTrue(np.array_equal(again, frame.reshape(3, 72, 96)))   # bit for bit
        crops = {r["image"].split("/")[-1]: r["crop"] for r in rec["images"]}
        self.assertEqual(crops["wide_1280x720.jpg"]["left"], 160)
        self.assertEqual(crops["narrow_100x90.png"]["pad_left_top_right_bottom"],
                         [10, 0, 10, 0])
        self.assertEqual((crops["square_100x100.png"]["top"],
                          crops["square_100x100.png"]["height"]), (12, 75))
        self.assertEqual(crops["portrait_90x120.png"]["height"], 67)
        self.assertEqual(crops["odd_171x128.png"]["left"], 0)  # round(0.5) = 0, not 1

        rc, out, err = run("reference_outputs.py", self.path("vint.yaml"), "--checkpoint",
                           self.vint, "--context", img("frame_00.png"), "--goal",
                           img("frame_05.png"), "--out", self.path("bad_ref.yaml"))
        self.assertEqual(rc, 2)
        self.assertIn("expected 4 --context images", err)
        rc, out, err = run("reference_outputs.py", self.path("vint.yaml"), "--checkpoint",
                           self.dar, "--context", *[img(f"frame_0{i}.png") for i in range(4)],
                           "--goal", img("frame_05.png"), "--out", self.path("bad_ref.yaml"))
        self.assertEqual(rc, 2)
        self.assertIn("not the checkpoint this bundle came from", err)

    def test_legacy_serialisation(self):
        path = self.path("legacy.pth")
        rc, out, err = run("make_authors_checkpoint.py", "--out", path, "--legacy-format",
                           "--data-parallel")
        self.assertEqual(rc, 0, err)
        rc, out, err = self.export(path, "legacy")
        self.assertEqual(rc, 0, err)
        self.assertEqual(err, "")
        with open(path, "rb") as f:
            data = f.read()
        with open(self.path("legacy_truncated.pth"), "wb") as f:
            f.write(data[:100000])
        self.assert_rejected(self.path("legacy_truncated.pth"), "truncated")

    def test_tolerance_failure_writes_nothing(self):
        rc, out, err = self.export(self.dar, "strict", "--tolerance", "1e-12")
        self.assertEqual(rc, 1)
        self.assertIn("exceeds the tolerance", err)
        self.assertFalse([f for f in os.listdir(self.dir) if f.startswith("strict")])

    # -- this project's format ---------------------------------------------------------------

    def test_project_checkpoint(self):
        import torch
        from gnm_tools import checkpoint as gnm_checkpoint
        from gnm_tools import model as gnm_model
        torch.manual_seed(0)
        model = gnm_model.GNM(width=0.25, last_channel=128, obs_encoding_size=64,
                              goal_encoding_size=64, goal_hidden_size=64, context_size=2)
        opt = torch.optim.Adam(model.parameters())
        path = self.path("project.pth")
        gnm_checkpoint.save_project_checkpoint(
            path, model, image_size=(85, 64), preprocess="crop_4_3_bicubic",
            data={"datasets": ["sim_small"], "metric_waypoint_spacing": 0.17},
            training={"epoch": 3, "step": 1200, "train_loss": 0.5}, optimizer=opt)
        plain = torch.load(path)
        self.assertEqual(plain["format"], "gnm-project")
        import pickletools
        import zipfile
        with zipfile.ZipFile(path) as z:
            pkl = z.read([n for n in z.namelist() if n.endswith("data.pkl")][0])
        globals_used = {arg for op, arg, _ in pickletools.genops(pkl)
                        if op.name == "GLOBAL"}
        self.assertTrue(all(g.split()[0] in ("torch", "torch._utils", "collections")
                            for g in globals_used), globals_used)
        loaded = gnm_checkpoint.load_checkpoint(path)
        self.assertEqual(loaded.config, model.config())
        rc, out, err = self.export(path, "project")
        self.assertEqual(rc, 0, err)
        meta = self.load_yaml(self.path("project.yaml"))
        self.assertEqual(meta["training"]["source_format"], "gnm-project")
        self.assertEqual(meta["training"]["epoch"], 3)
        self.assertEqual(meta["training"]["metric_waypoint_spacing"], 0.17)
        self.assertEqual(meta["training"]["datasets"], ["sim_small"])
        self.assertEqual(meta["width"], 0.25)
        self.assertEqual(meta["context_size"], 2)

    # -- bad input ---------------------------------------------------------------------------

    def assert_rejected(self, path, fragment):
        rc, out, err = self.export(path, "rejected")
        self.assertEqual(rc, 2, err)
        self.assertIn(fragment, err)
        self.assertEqual(len(err.strip().splitlines()), 1, err)
        self.assertFalse([f for f in os.listdir(self.dir) if f.startswith("rejected")])

    def test_bad_checkpoints(self):
        import torch
        import torchvision
        rc, out, err = self.export(self.path("missing.pth"), "rejected", fresh=True)
        self.assertEqual((rc, err.count("\n")), (2, 1), err)
        self.assert_rejected(self.path("missing.pth"), "no such file")
        with open(self.dar, "rb") as f:
            data = f.read()
        with open(self.path("truncated.pth"), "wb") as f:
            f.write(data[: len(data) // 2])
        self.assert_rejected(self.path("truncated.pth"), "truncated or damaged zip")
        with open(self.path("text.pth"), "w") as f:
            f.write("this is not a checkpoint\n")
        self.assert_rejected(self.path("text.pth"), "expected a torch.save checkpoint")
        open(self.path("empty.pth"), "w").close()
        self.assert_rejected(self.path("empty.pth"), "empty file")
        torch.save(torch.zeros(3), self.path("tensor.pth"))
        self.assert_rejected(self.path("tensor.pth"), "expected a dict with 'model'")
        torch.save({"model": torchvision.models.mobilenet_v2().state_dict()},
                   self.path("other.pth"))
        self.assert_rejected(self.path("other.pth"), "not a GNM")
        torch.save({"weights": 1, "epoch": 2}, self.path("dict.pth"))
        self.assert_rejected(self.path("dict.pth"), "expected an official GNM checkpoint")


class PreprocessTest(unittest.TestCase):
    def test_spec_matches_pillow_and_torch(self):
        from gnm_tools import preprocess as P
        for i, (w, h) in enumerate(((160, 120), (1280, 720), (100, 90), (100, 100),
                                    (90, 120), (171, 128))):
            rgb = P.test_image(w, h, seed=i)
            for method in P.PREPROCESS_METHODS:
                a = P.preprocess_frame(rgb, (85, 64), method)
                b = P.preprocess_frame_spec(rgb, (85, 64), method)
                self.assertEqual(a.shape, (3, 64, 85))
                self.assertLessEqual(float(np.abs(a - b).max()), 1e-6, (w, h, method))
            from PIL import Image
            crop = np.ascontiguousarray(P.center_crop(rgb, *P.crop_box_4_3(w, h)))
            self.assertTrue(np.array_equal(
                np.asarray(Image.fromarray(crop).resize((85, 64), Image.BICUBIC)),
                P.pil_bicubic_resize(crop, 85, 64)))

    def test_model_self_check(self):
        rc, out, err = run("-m", "gnm_tools.model")
        self.assertEqual(rc, 0, err)
        self.assertIn("638 state-dict entries, 8,663,797 trainable parameters", out)


if __name__ == "__main__":
    unittest.main()
