#!/usr/bin/python3
"""Checks of gnm_tools/dataset.py and the statistics of gnm_tools/evaluation.py (no training).

    test_gnm_dataset.py [--keep]

Sampling and labels against hand-made trajectories (straight, left turn), the bad-data
messages and exit codes (missing image, malformed pickle, too-short trajectory, empty split),
the frame cache, and Spearman against SciPy where it is installed. Exit 0 when all pass, 1
otherwise. A few seconds on 2 cores; run from anywhere (ctest calls it).
"""

import math
import os
import pickle
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
sys.path.insert(0, SCRIPTS)

from gnm_tools import dataset as gnm_dataset  # noqa: E402
from gnm_tools import sampling  # noqa: E402
from gnm_tools import evaluation  # noqa: E402
from gnm_tools import network_input  # noqa: E402

FAILURES = []


def check(cond: bool, what: str) -> None:
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def fake_split(trajs, spacing=0.1, size=(85, 64)) -> gnm_dataset.SplitData:
    """A SplitData from [(position [T, 2], yaw [T])], frames = the frame index as colour."""
    spec = gnm_dataset.DatasetSpec("fake", "/nonexistent", "/nonexistent", spacing)
    rows, out, pos, yaw = 0, [], [], []
    for i, (p, y) in enumerate(trajs):
        out.append(gnm_dataset.Trajectory(0, f"t{i}", "/nonexistent", rows, len(p)))
        pos.append(p)
        yaw.append(y)
        rows += len(p)
    frames = (np.arange(rows) % 256).astype(np.uint8)[:, None, None, None] * np.ones(
        (1, size[1], size[0], 3), np.uint8)
    return gnm_dataset.SplitData([spec], "train", size, "crop_4_3_bicubic", frames,
                                 np.concatenate(pos), np.concatenate(yaw),
                                 np.zeros(rows, np.int32), out)


def test_labels() -> None:
    T, step = 40, 0.1
    theta = 0.7
    i = np.arange(T)
    straight = (np.stack([i * step * math.cos(theta), i * step * math.sin(theta)], 1) + 3.0,
                np.full(T, theta))
    r, w = 2.0, 0.05      # left turn: a counter-clockwise arc of radius 2 m
    ang = i * w
    left = (np.stack([r * np.sin(ang), r * (1 - np.cos(ang))], 1), ang.copy())
    data = fake_split([straight, left], spacing=step)
    s = sampling.Sampler(data, context_size=5, len_traj_pred=5)
    a = s.action_labels(np.array([0]), np.array([10]))[0]
    check(np.allclose(a[:, 0], np.arange(1, 6), atol=1e-9) and np.allclose(a[:, 1], 0, atol=1e-9)
          and np.allclose(a[:, 2], 1) and np.allclose(a[:, 3], 0, atol=1e-9),
          "straight trajectory: waypoints (k, 0, 1, 0) in units of the spacing")
    b = s.action_labels(np.array([1]), np.array([10]))[0]
    check(np.all(b[:, 1] > 0) and np.all(b[:, 3] > 0) and np.all(np.diff(b[:, 0]) > 0),
          "left turn: y > 0 and sin(dyaw) > 0 (x forward, y left)")
    check(abs(math.atan2(b[-1, 3], b[-1, 2]) - 5 * w) < 1e-6, "dyaw of waypoint 5 = 5 * 0.05")
    raw = sampling.Sampler(data, 5, 5, normalised=False).action_labels(
        np.array([0]), np.array([10]))[0]
    check(np.allclose(raw[:, 0], step * np.arange(1, 6)), "--unnormalised: metres")
    check(len(s) == 2 * (T - 5 - 5), "observations per trajectory: T - k - L")

    rng = np.random.default_rng(0)
    batch = s.make_batch(np.arange(len(s)).repeat(20), rng)
    traj = s.sample_traj[np.arange(len(s)).repeat(20)]
    t = s.sample_time[np.arange(len(s)).repeat(20)]
    cur = s.traj_start[traj] + t
    ctx = batch.frame_index[:, :-1]
    check(np.array_equal(ctx[:, -1], cur) and np.all(np.diff(ctx, axis=1) == 1),
          "context: k consecutive frames before the current one, oldest first")
    pos = ~batch.negative
    goal = batch.frame_index[:, -1]
    check(np.array_equal(goal[pos] - cur[pos], batch.distance[pos].astype(np.int64)),
          "positives: goal = current + label, same trajectory")
    check(batch.distance.min() >= 0 and batch.distance.max() <= 20 and
          set(np.unique(batch.distance[pos])) == set(range(21)), "labels cover 0..20")
    neg_traj = np.searchsorted(s.traj_start, goal[batch.negative], side="right") - 1
    check(batch.negative.any() and np.all(batch.distance[batch.negative] == 20) and
          np.all(neg_traj != traj[batch.negative]), "negatives: other trajectory, label 20")
    m = batch.action_mask > 0
    check(np.all((batch.distance[m] >= 2) & (batch.distance[m] <= 10)) and
          not np.any(m & batch.negative) and
          np.all(m[pos & (batch.distance >= 2) & (batch.distance <= 10)]),
          "action mask exactly on positives 2..10 ahead")
    check(not batch.turning[traj == 0].any(), "straight samples are not turning")
    s0 = sampling.Sampler(data, context_size=0, len_traj_pred=5, min_history=5)
    ev = sampling.build_eval_set(s0, 5, 2)
    ev5 = sampling.build_eval_set(sampling.Sampler(data, 5, 5, min_history=5), 5, 2)
    check(np.array_equal(ev.goal_frame, ev5.goal_frame) and
          np.array_equal(ev.obs_time, ev5.obs_time),
          "evaluation set identical for context 0 and 5 (ablations comparable)")


def test_metrics() -> None:
    a = np.array([1.0, 2.0, 2.0, 5.0, 3.0, 3.0, 3.0, 0.5])
    b = np.array([2.0, 1.0, 4.0, 4.0, 7.0, 6.0, 6.0, 0.0])
    ours = evaluation.spearman(a, b)
    try:
        from scipy.stats import spearmanr
        ref = float(spearmanr(a, b).correlation)
        check(abs(ours - ref) < 1e-12, f"spearman with ties = scipy ({ours:.6f})")
    except ImportError:
        check(abs(evaluation.spearman(np.arange(5.0), np.arange(5.0) ** 2) - 1) < 1e-12,
              "spearman of a monotone map is 1 (no scipy)")
    check(abs(evaluation.spearman(np.arange(6.0), -np.arange(6.0)) + 1) < 1e-12,
          "spearman reversed = -1")
    check(math.isnan(evaluation.spearman(np.ones(4), np.arange(4.0))), "constant -> NaN")

    T = 60
    i = np.arange(T)
    trajs = [(np.stack([i * 0.1, np.zeros(T)], 1) + k, np.zeros(T)) for k in range(3)]
    data = fake_split(trajs)
    s = sampling.Sampler(data, 5, 5, min_history=5)
    ev = sampling.build_eval_set(s, 10, 2)
    perfect = ev.goal_dist.astype(np.float32) + 0.01 * ev.goal_negative
    acts = ev.actions[ev.goal_obs]
    r = evaluation.score(ev, data, perfect, acts)["all"]
    check(r["pairwise_acc_far"] == 1.0 and r["pairwise_acc_negative"] == 1.0 and
          abs(r["spearman_per_obs"] - 1) < 1e-12, "perfect distances score 1")
    check(r["endpoint_error"] < 1e-6 and abs(r["waypoint_cos_sim"] - 1) < 1e-6 and
          r["straight_endpoint_error"] < 1e-6, "perfect waypoints: error 0, cosine 1; "
          "straight baseline exact on straight data")
    r = evaluation.score(ev, data, -perfect, acts)["all"]
    check(r["pairwise_acc_far"] == 0.0, "reversed distances score 0")


def write_bad(root: str) -> str:
    gnm_dataset.write_synthetic_dataset(root, datasets=1, trajectories=4, length=16,
                                        image_size=(64, 48), seed=3)
    return os.path.join(root, "synth_robot0")


def expect_error(fn, needle: str, what: str) -> None:
    try:
        fn()
    except gnm_dataset.DataError as e:
        msg = str(e)
        check(needle in msg and "\n" not in msg, f"{what}: one-line error naming {needle!r}")
        return
    check(False, f"{what}: expected DataError")


def test_bad_data(tmp: str) -> None:
    root = os.path.join(tmp, "bad")
    ds = write_bad(root)
    specs = gnm_dataset.load_data_config(root)
    names = gnm_dataset.read_split(specs[0], "train")
    load = lambda policy: gnm_dataset.load_split(specs, "train", (64, 48), on_bad_data=policy,
                                                 cache_dir=None, quiet=True)
    good = load("stop")
    check(len(good.trajectories) == len(names), "clean dataset loads")
    img = os.path.join(ds, names[0], "7.jpg")
    os.rename(img, img + ".away")
    expect_error(lambda: load("stop"), img, "missing image, --on-bad-data stop")
    skipped = load("skip")
    check(len(skipped.trajectories) == len(names) - 1 and img in skipped.skipped[0],
          "missing image, --on-bad-data skip: trajectory left out, file named")
    os.rename(img + ".away", img)
    pkl = os.path.join(ds, names[1], gnm_dataset.TRAJ_DATA)
    shutil.copy(pkl, pkl + ".orig")
    with open(pkl, "wb") as f:
        f.write(b"\x80\x02}q\x00(X\x08\x00\x00\x00posi")
    expect_error(lambda: load("stop"), pkl, "truncated pickle")
    with open(pkl, "wb") as f:
        pickle.dump({"position": np.zeros((16, 3, 2))}, f)
    expect_error(lambda: load("stop"), pkl, "pickle without yaw")
    with open(pkl, "wb") as f:
        f.write(b"cos\nsystem\n(S'true'\ntR.")
    expect_error(lambda: load("stop"), pkl, "pickle that calls code")
    with open(pkl, "wb") as f:     # lists and yaw [T, 1] are read like the authors' arrays
        pickle.dump({"position": [[0.1 * k, 0.0] for k in range(16)],
                     "yaw": [[0.0]] * 16}, f)
    check(len(load("stop").trajectories) == len(names), "lists and yaw [T, 1] accepted")
    with open(pkl, "wb") as f:     # the byte layout a C++ writer emits
        f.write(gnm_dataset.minimal_traj_pickle(np.arange(32.0).reshape(16, 2), np.ones(16)))
    got = pickle.load(open(pkl, "rb"))
    check(got["position"].dtype == np.float64 and got["position"].shape == (16, 2) and
          np.array_equal(got["position"], np.arange(32.0).reshape(16, 2)) and
          np.array_equal(got["yaw"], np.ones(16)) and
          len(load("stop").trajectories) == len(names),
          "minimal_traj_pickle: pickle and the loader read the arrays back exactly")
    gnm_dataset.write_traj_data(pkl, np.zeros((5, 2)), np.zeros(5))
    expect_error(lambda: load("stop"), pkl, "too-short trajectory")
    shutil.copy(pkl + ".orig", pkl)
    split = os.path.join(root, "splits", "synth_robot0", "test", gnm_dataset.TRAJ_NAMES)
    open(split, "w").close()
    expect_error(lambda: gnm_dataset.load_split(specs, "test", (64, 48), cache_dir=None,
                                                quiet=True), split, "empty split")
    rc = subprocess.run([sys.executable, os.path.join(SCRIPTS, "gnm_dataset.py"), "check",
                         root, "--no-cache"], capture_output=True, text=True)
    check(rc.returncode == 2 and split in rc.stderr and len(rc.stderr.strip().splitlines()) == 1,
          "gnm_dataset.py check: exit 2, one line naming the empty split")
    with open(os.path.join(root, "data_config.yaml"), "w") as f:
        f.write("datasets:\n  synth_robot0:\n    frame_rate: 4\n")
    expect_error(lambda: gnm_dataset.load_data_config(root), "metric_waypoint_spacing",
                 "data_config without metric_waypoint_spacing")


def synthetic_specs(tmp: str, name: str, seed: int):
    """A small synthetic dataset (one robot, three trajectories) under tmp/name, and its specs."""
    root = os.path.join(tmp, name)
    gnm_dataset.write_synthetic_dataset(root, datasets=1, trajectories=3, length=20,
                                        image_size=(120, 90), seed=seed)
    return root, gnm_dataset.load_data_config(root)


def test_cache(tmp: str) -> None:
    root, specs = synthetic_specs(tmp, "cache", 5)
    a = gnm_dataset.load_split(specs, "train", (85, 64), quiet=True)
    files = os.listdir(os.path.join(root, ".gnm_cache"))
    b = gnm_dataset.load_split(specs, "train", (85, 64), quiet=True)
    check(len(files) == 1 and np.array_equal(a.frames, b.frames), "frame cache written and "
          "read back identically")
    from gnm_tools import preprocess as gnm_preprocess
    tr = a.trajectories[0]
    rgb = gnm_preprocess.load_image_rgb(os.path.join(tr.folder, "3.jpg"))
    ref = gnm_preprocess.preprocess_frame(rgb, (85, 64), "crop_4_3_bicubic")
    mine = network_input.to_network_input(a.frames[None, tr.start + 3:tr.start + 4])[0].numpy()
    check(np.abs(ref - mine).max() < 1e-5, "cached frames + to_network_input = the bundle's "
          "preprocess_frame (crop 4:3, Pillow bicubic, ImageNet)")


def test_second_view(tmp: str) -> None:
    _, specs = synthetic_specs(tmp, "views", 6)
    plain = gnm_dataset.load_split(specs, "train", (85, 64), quiet=True)
    viewed = plain.trajectories[0]
    view_dir = os.path.join(viewed.folder, gnm_dataset.VIEW_DIR)
    os.makedirs(view_dir)
    import cv2
    for i in range(viewed.length):       # a "second mount": the frame upside down
        img = cv2.imread(os.path.join(viewed.folder, f"{i}.jpg"))
        cv2.imwrite(os.path.join(view_dir, f"{i}.jpg"), img[::-1].copy())
    a = gnm_dataset.load_split(specs, "train", (85, 64), quiet=True)
    b = gnm_dataset.load_split(specs, "train", (85, 64), quiet=True)
    tr = next(t for t in a.trajectories if t.name == viewed.name)
    others = [t for t in a.trajectories if t.name != viewed.name]
    check(tr.view_start == tr.start + tr.length and all(t.view_start == -1 for t in others),
          "a trajectory with view/ has its second view right after its frames; others none")
    check(a.num_frames == plain.num_frames + tr.length and np.array_equal(a.frames, b.frames),
          "the second view is loaded, cached and read back (the old cache is not reused)")
    check(np.array_equal(a.position[tr.view_start:tr.view_start + tr.length],
                         a.position[tr.start:tr.start + tr.length]),
          "a view row has its frame's pose")
    check(not np.array_equal(a.frames[tr.view_start + 4], a.frames[tr.start + 4]),
          "view rows hold the view images")
    smp = sampling.Sampler(a, cross_view_prob=1.0)
    rng = np.random.default_rng(0)
    ids = np.flatnonzero(smp.sample_traj == a.trajectories.index(tr))
    batch = smp.make_batch(np.repeat(ids, 20), rng)
    pos = ~batch.negative
    in_view = batch.frame_index >= tr.view_start
    goal_side = in_view[pos, -1] & ~in_view[pos, :-1].any(1)
    obs_side = ~in_view[pos, -1] & in_view[pos, :-1].all(1)
    check(bool(np.all(goal_side | obs_side)) and goal_side.any() and obs_side.any(),
          "cross-view samples take either the goal or the whole observation from the view")
    off = np.where(in_view, batch.frame_index - tr.view_start, batch.frame_index - tr.start)
    check(bool(np.all(off[pos, -1] - off[pos, -2] == batch.distance[pos])),
          "a cross-view goal keeps its distance label")
    ev = sampling.build_eval_set(sampling.Sampler(a), 10, 0, cross_view=True)
    check(bool(np.all(ev.goal_frame >= tr.view_start)) and len(ev.goal_frame) > 0,
          "the cross-view evaluation takes every goal from the second view")
    try:
        sampling.build_eval_set(sampling.Sampler(plain), 10, 0, cross_view=True)
        check(False, "cross-view evaluation without views is refused")
    except gnm_dataset.DataError as e:
        check("second view" in str(e), "cross-view evaluation without views is refused")


def main() -> int:
    tmp = tempfile.mkdtemp(prefix="gnm_dataset_test.")
    try:
        test_labels()
        test_metrics()
        test_bad_data(tmp)
        test_cache(tmp)
        test_second_view(tmp)
    finally:
        if "--keep" not in sys.argv:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'FAILED: ' + str(len(FAILURES)) if FAILURES else 'all passed'}")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
