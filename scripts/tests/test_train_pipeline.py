#!/usr/bin/python3
"""Toy-size training pipeline: synthetic data -> train -> checkpoint -> resume -> bundle -> eval.

    test_train_pipeline.py [--keep] [--workdir DIR]

Writes a tiny dataset in the authors' exact format (gnm_dataset.write_synthetic_dataset: two
"robots", moving-texture frames, traj_data.pkl, data_config.yaml, split files), trains a
width-0.25 GNM for 8 steps in two sittings (train.py --session-steps 4, then --resume),
which exports the bundle through export_gnm.py; checks the files, the checkpoint records, the
log, that the resumed run equals an uninterrupted 8-step run bit for bit, that the bundle YAML has
every key the runtime reads (and the files' sha256), and that eval_offline.py scores the bundle
(OpenCV DNN) like its checkpoint (PyTorch). Also: --init-from, a bad --data exits 2.
It checks that the pipeline works, not the scores. Exit 0 when all pass; about 40 s on 2 cores.
"""

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
sys.path.insert(0, SCRIPTS)
PY = sys.executable

FAILURES = []
BUNDLE_KEYS = ("format_version", "architecture", "onnx", "context_size", "len_traj_pred",
               "learn_angle", "image_size", "channels_order", "normalisation", "preprocess",
               "frame_order", "obs_encoding_size", "graph_does_cumsum",
               "graph_normalises_angle", "angle_normalise_eps", "waypoints_normalised",
               "parameters", "width", "last_channel", "goal_encoding_size", "goal_hidden_size",
               "training", "export")


def check(cond: bool, what: str) -> None:
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def run(args, expect=0, what=""):
    t0 = time.time()
    p = subprocess.run([PY] + args, capture_output=True, text=True, cwd=SCRIPTS)
    ok = p.returncode == expect
    check(ok, f"{what or os.path.basename(args[0])} exits {expect} ({time.time() - t0:.1f} s)")
    if not ok:
        print(p.stdout[-3000:], p.stderr[-3000:], sep="\n")
    return p


def main() -> int:
    work = None
    if "--workdir" in sys.argv:
        work = sys.argv[sys.argv.index("--workdir") + 1]
        os.makedirs(work, exist_ok=True)
    tmp = work or tempfile.mkdtemp(prefix="gnm_train_test.")
    t_start = time.time()
    try:
        from gnm_tools import dataset as gnm_dataset
        data = os.path.join(tmp, "data")
        shutil.rmtree(data, ignore_errors=True)
        gnm_dataset.write_synthetic_dataset(data, datasets=2, trajectories=6, length=32,
                                            image_size=(160, 120), seed=1)
        check(os.path.isfile(os.path.join(data, "synth_robot0", "world0_traj0", "0.jpg")) and
              os.path.isfile(os.path.join(data, "synth_robot1", "world2_traj5",
                                          "traj_data.pkl")) and
              os.path.isfile(os.path.join(data, "splits", "synth_robot1", "test",
                                          "traj_names.txt")),
              "synthetic dataset in the authors' layout")
        tiny = ["--width", "0.25", "--last-channel", "64", "--encoding-size", "64",
                "--batch", "8", "--log-every", "2", "--eval-obs", "6", "--threads", "2",
                "--data", data, "--augment", "--flip", "--turn-weight", "2",
                "--lr-decay", "cosine"]
        run_a = os.path.join(tmp, "run_a")
        run_b = os.path.join(tmp, "run_b")
        for d in (run_a, run_b):
            shutil.rmtree(d, ignore_errors=True)
        run(["train.py", *tiny, "--out-dir", run_a, "--steps", "8", "--no-export",
             "--no-eval"], what="train.py 8 steps uninterrupted")
        run(["train.py", *tiny, "--out-dir", run_b, "--steps", "8", "--session-steps", "4"],
            what="train.py 8 steps, session stops after 4")
        latest = os.path.join(run_b, "checkpoint_latest.pth")
        check(os.path.isfile(latest), "checkpoint_latest.pth written")
        p = run(["train.py", *tiny, "--out-dir", run_b, "--steps", "8", "--resume"],
                what="train.py --resume to 8 steps, then export")
        check("resuming at step 4" in p.stdout, "resume starts at step 4")

        import torch
        from gnm_tools import checkpoint as gnm_checkpoint
        a = torch.load(os.path.join(run_a, "checkpoint_latest.pth"), map_location="cpu")
        b = torch.load(latest, map_location="cpu")
        check(a["training"]["step"] == 8 and b["training"]["step"] == 8, "both at step 8")
        same = all(torch.equal(a["model_state"][k], b["model_state"][k])
                   for k in a["model_state"])
        check(same, "4 steps + resume + 4 steps == 8 steps (weights bit-identical)")
        check("optimizer_state" in b and b["data"]["preprocess"] == "crop_4_3_bicubic" and
              b["data"]["image_size"] == [85, 64] and
              set(b["data"]["metric_waypoint_spacing_per_dataset"]) ==
              {"synth_robot0", "synth_robot1"} and b["data"]["waypoints_normalised"] is True,
              "checkpoint records optimizer, image size, preprocess, spacing per dataset")
        loaded = gnm_checkpoint.load_checkpoint(latest)
        check(loaded.source_format == "gnm-project" and loaded.config["width"] == 0.25,
              "gnm_checkpoint.load_checkpoint reads it")

        with open(os.path.join(run_b, "log.jsonl")) as f:
            log = [json.loads(line) for line in f]
        types = [r["type"] for r in log]
        check(types.count("start") == 2 and "train" in types and "eval" in types and
              types[-1] == "end", "log.jsonl: start, train, eval, end records")
        ev = [r for r in log if r["type"] == "eval"][-1]["scores"]["all"]
        check(all(k in ev for k in ("pairwise_acc_far", "pairwise_acc_negative",
                                    "spearman_per_obs", "waypoint_cos_sim", "endpoint_error",
                                    "straight_endpoint_error")), "eval record has the scores")

        import yaml
        name = os.path.join(run_b, "gnm")
        with open(name + ".yaml") as f:
            meta = yaml.safe_load(f)
        missing = [k for k in BUNDLE_KEYS if k not in meta]
        check(not missing, f"bundle yaml complete (missing: {missing})")
        for part in ("obs_encoder", "goal_predictor"):
            path = os.path.join(run_b, meta["onnx"][part]["file"])
            with open(path, "rb") as f:
                digest = hashlib.sha256(f.read()).hexdigest()
            check(digest == meta["onnx"][part]["sha256"], f"{part} file and sha256")
        check(os.path.isfile(name + ".pth") and
              torch.load(name + ".pth", map_location="cpu").get("optimizer_state") is None,
              "weights-only gnm.pth beside the bundle")
        tr = meta["training"]
        check(tr.get("metric_waypoint_spacing") == 0.15 and "data_mixture" in tr and
              "synth_robot1" in tr["data_mixture"] and tr.get("step") == 8 and
              meta["preprocess"] == "crop_4_3_bicubic" and meta["image_size"] == [85, 64],
              "bundle records spacing, data mixture, steps, preprocess")

        scores = {}
        for model in (name + ".yaml", latest):
            out = os.path.join(tmp, os.path.basename(model) + ".json")
            run(["eval_offline.py", model, "--data", data, "--max-obs", "6", "--goal-relight",
                 "1", "--out", out], what=f"eval_offline.py {os.path.basename(model)}")
            with open(out) as f:
                scores[model] = json.load(f)
        sb, sc = scores[name + ".yaml"], scores[latest]
        check(sb["runtime"] == "opencv-dnn" and sc["runtime"] == "pytorch" and
              "pixel_baseline" in sb, "eval_offline: bundle via OpenCV, checkpoint via PyTorch")
        ab, ac = sb["scores"]["all"], sc["scores"]["all"]
        check(abs(ab["endpoint_error"] - ac["endpoint_error"]) < 1e-3 and
              abs(ab["dist_mae"] - ac["dist_mae"]) < 1e-3,
              "bundle and checkpoint give the same scores")
        check(all(-1.0 <= ab.get(k, 2.0) <= 1.0 for k in ("lateral_corr", "final_turn_corr")),
              "eval_offline scores whether the waypoints follow the labels sideways")
        rb, rc = sb.get("goal_relit", {}), sc.get("goal_relit", {})
        check(rb.get("stops") == 1 and "pixel_baseline" in rb and "pairwise_acc_drop" in rb and
              abs(rb["scores"]["all"]["dist_mae"] - rc["scores"]["all"]["dist_mae"]) < 1e-3,
              "eval_offline --goal-relight: the same relit goals for the bundle and checkpoint")
        check(tr.get("augment") is True and tr.get("light_augment") == "independent" and
              tr.get("light_stops") == 1.0,
              "the bundle records the photometric recipe (--augment: independent, 1 stop)")

        run(["train.py", "--data", data, "--out-dir", os.path.join(tmp, "run_c"),
             "--init-from", latest, "--steps", "1", "--batch", "4", "--no-eval",
             "--no-export"], what="train.py --init-from")
        p = run(["train.py", "--data", os.path.join(tmp, "nowhere"), "--out-dir",
                 os.path.join(tmp, "run_d"), "--steps", "1"], expect=2,
                what="train.py with a missing --data")
        check(len(p.stderr.strip().splitlines()) == 1 and "nowhere" in p.stderr,
              "bad --data: one line naming the path")
    finally:
        if "--keep" not in sys.argv and work is None:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'FAILED: ' + str(len(FAILURES)) if FAILURES else 'all passed'} "
          f"({time.time() - t_start:.1f} s)")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
