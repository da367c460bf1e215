#!/usr/bin/python3
"""Photometric augmentation and the relit goals of the offline evaluation (a few seconds).

    test_photometric.py

gnm_tools/photometric.py: draws stay in the recipe's ranges, the context's and the goal's
light are drawn apart (and a little per context frame), apply() does exposure, white balance,
blur and noise as documented and is reproducible from the draws; train.py's InputMaker
(gnm_tools/batches.py) draws the context and the goal apart under --augment (independent) and
gives each shard of a batch the rows of the whole batch; relight_goals changes exposure by exactly +-STOPS, per pair
whatever the batch; evaluation.evaluate reports goal_relit beside the unchanged scores.
Exit 0 when all pass.
"""

import argparse
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import torch  # noqa: E402

from gnm_tools import dataset as gnm_dataset  # noqa: E402
from gnm_tools import sampling  # noqa: E402
from gnm_tools import photometric as ph  # noqa: E402
from gnm_tools.batches import InputMaker  # noqa: E402

FAILURES = []


def check(cond: bool, what: str) -> None:
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def test_draws() -> None:
    rng = np.random.default_rng(1)
    b, f = 2000, 6
    params, seed = ph.draw(rng, b, f, stops=1.0, per_frame=True)
    check(params.shape == (b, 6 * f + 2) and isinstance(seed, int), "draw: one row a sample")
    scale = params[:, :3 * f].reshape(b, f, 3)
    bias = params[:, 3 * f:6 * f].reshape(b, f, 3)
    contrast = 1.0 / (1.0 + bias / (scale * ph.MID_GREY))  # scale = g c, bias = g (1 - c) 127.5
    gain = scale / contrast
    stops = np.log2(gain.mean(2))                          # white balance averages out roughly
    check(np.allclose(contrast, contrast[:, :1, :1], atol=1e-4) and
          contrast.min() >= ph.CONTRAST[0] - 1e-4 and contrast.max() <= ph.CONTRAST[1] + 1e-4,
          "one contrast a sample, in its range")
    lim = 1.0 + ph.FRAME_STOPS + 2 * (ph.WHITE_BALANCE_LOG + ph.FRAME_WHITE_BALANCE_LOG) / math.log(2)
    check(stops.min() < -0.9 and stops.max() > 0.9 and np.abs(stops).max() <= lim,
          f"exposure covers +-1 stop (drawn {stops.min():.2f}..{stops.max():.2f})")
    spread = np.ptp(np.log2(gain[:, :, 1]), axis=1)        # green across the sample's frames
    check(0 < spread.max() <= 2 * (ph.FRAME_STOPS + ph.FRAME_WHITE_BALANCE_LOG / math.log(2)) + 1e-5,
          "each context frame moves a little on its own")
    noise, blur = params[:, -2], params[:, -1]
    check(noise.min() >= ph.NOISE_SIGMA[0] and noise.max() <= ph.NOISE_SIGMA[1] and
          abs((blur > 0).mean() - ph.BLUR_PROB) < 0.05 and
          blur[blur > 0].min() >= ph.BLUR_SIGMA[0] - 1e-6, "noise and blur in their ranges")
    g, _ = ph.draw(np.random.default_rng(1), b, 1, stops=1.0, per_frame=False)
    check(g.shape == (b, 8), "a goal is one frame")


def test_apply() -> None:
    h, w, f = 16, 20, 2
    x = torch.full((3, h, w, 3 * f), 100.0)
    params = np.zeros((3, 6 * f + 2), np.float32)
    params[:, :3 * f] = 1.0
    params[0, :3 * f] = 2.0                                 # one stop up, nothing else
    params[1, :3 * f] = [0.5, 1.0, 1.5] * f                 # a white-balance shift
    params[2, -2] = 3.0                                     # noise only
    seeds = torch.tensor([7, 3, 0], dtype=torch.int64)     # noise seed, batch rows, first row
    y = x.clone()
    ph.apply(y, torch.from_numpy(params), seeds, torch)
    check(torch.allclose(y[0], torch.full_like(y[0], 200.0)), "exposure: values x 2^stops")
    check(torch.allclose(y[1, 0, 0, :3], torch.tensor([50.0, 100.0, 150.0])),
          "white balance: per-channel gains")
    check(abs(float((y[2] - 100).std()) - 3.0) < 0.3, "noise: the drawn sigma")
    z = x.clone()
    ph.apply(z, torch.from_numpy(params), seeds, torch)
    check(torch.equal(y, z), "the same draws, the same images")
    w_ = x[2:].clone()
    ph.apply(w_, torch.from_numpy(params[2:]), torch.tensor([7, 3, 2]), torch)
    check(torch.equal(w_, y[2:]), "a shard of the batch gets the whole batch's noise rows")
    # Blur: an edge is softened, a flat image is not changed.
    e = torch.zeros((1, h, w, 3))
    e[:, :, w // 2:] = 200.0
    bp = np.zeros((1, 8), np.float32)
    bp[:, :3] = 1.0
    bp[:, -1] = 1.0
    ph.apply(e, torch.from_numpy(bp), torch.tensor([0, 1, 0]), torch)
    row = e[0, h // 2, :, 0]
    check(0 < float(row[w // 2 - 1]) < 100 < float(row[w // 2]) < 200 and
          float(row[0]) == 0 and abs(float(row[-1]) - 200) < 1e-3, "blur softens an edge only")
    sat = torch.full((1, 4, 4, 3), 250.0)
    sp = np.zeros((1, 8), np.float32)
    sp[:, :3] = 2.0
    ph.apply(sat, torch.from_numpy(sp), torch.tensor([0, 1, 0]), torch)
    check(float(sat.max()) == 255.0, "a brighter exposure saturates at 255")


def tiny_batch(b=8, f=3, h=12, w=16):
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, (40, h, w, 3), dtype=np.uint8)
    batch = sampling.Batch(frame_index=rng.integers(0, 40, (b, f + 1)),
                              distance=np.zeros(b, np.float32),
                              actions=np.zeros((b, 5, 4), np.float32),
                              action_mask=np.ones(b, np.float32), turning=np.zeros(b, bool),
                              negative=np.zeros(b, bool))
    return frames, batch


def test_input_maker() -> None:
    frames, batch = tiny_batch()
    args = argparse.Namespace(augment=True, light_augment="independent", light_stops=1.0,
                              flip=False, turn_weight=1.0, no_channels_last=False)
    maker = InputMaker(frames, args, torch)
    full = maker(batch, np.random.default_rng(5))
    halves = [maker(batch, np.random.default_rng(5), (lo, lo + 4)) for lo in (0, 4)]
    check(all(torch.equal(torch.cat([h[i] for h in halves]), full[i]) for i in range(2)),
          "independent light: each shard gets the rows of the whole batch")
    # The goal is relit apart from the context: feed the same frame as the current frame and
    # the goal, and they come out different (without augmentation, identical).
    batch.frame_index[:, -1] = batch.frame_index[:, -2]
    obs, goal = maker(batch, np.random.default_rng(6))[:2]
    cur, gl = obs[:, -3:], goal
    check(float((cur - gl).abs().amax(dim=(1, 2, 3)).min()) > 0.05,
          "the goal's light is drawn apart from the context's")
    plain = InputMaker(frames, argparse.Namespace(
        augment=False, light_augment="independent", light_stops=1.0, flip=False,
        turn_weight=1.0, no_channels_last=False), torch)
    obs, goal = plain(batch, np.random.default_rng(6))[:2]
    check(torch.equal(obs[:, -3:], goal), "without --augment the goal is the frame as recorded")
    shared = InputMaker(frames, argparse.Namespace(
        augment=True, light_augment="shared", light_stops=1.0, flip=False, turn_weight=1.0,
        no_channels_last=False), torch)
    prep = shared.prepare(batch, np.random.default_rng(6))
    check(prep[5].numel() > 0 and prep[10].numel() == 0, "shared: the original colour jitter")


def test_relight_goals() -> None:
    rng = np.random.default_rng(2)
    goals = rng.integers(40, 120, (10, 8, 8, 3), dtype=np.uint8)
    ids = np.arange(100, 110)
    r = ph.relight_goals(goals, ids, stops=1.0, noise=0.0, seed=9)
    ratio = r.astype(np.float64).mean((1, 2, 3)) / goals.astype(np.float64).mean((1, 2, 3))
    check(np.all(np.isclose(ratio, 2.0, atol=0.02) | np.isclose(ratio, 0.5, atol=0.02)) and
          (ratio > 1).any() and (ratio < 1).any(), "relit goals: exactly one stop up or down")
    part = ph.relight_goals(goals[3:5], ids[3:5], stops=1.0, noise=2.0, seed=9)
    whole = ph.relight_goals(goals, ids, stops=1.0, noise=2.0, seed=9)
    check(np.array_equal(part, whole[3:5]), "a pair's relit goal does not depend on its batch")
    other = ph.relight_goals(goals, ids, stops=1.0, noise=2.0, seed=10)
    check(not np.array_equal(other, whole), "another seed, other draws")


def test_eval_relit() -> None:
    from gnm_tools import evaluation
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        gnm_dataset.write_synthetic_dataset(tmp, datasets=1, trajectories=4, length=30,
                                            image_size=(64, 48), seed=3)
        specs = gnm_dataset.load_specs([tmp], None)
        data = gnm_dataset.load_split(specs, "test", (85, 64), "crop_4_3_bicubic", "stop",
                                      min_length=10, cache_dir=None, threads=1, quiet=True)
        sampler = sampling.Sampler(data, 5, 5, True,
                                      min_history=gnm_dataset.EVAL_MIN_HISTORY)
        ev = sampling.build_eval_set(sampler, 4, 2, 1)

        class PixelPredictor:
            """Distance = mean |current frame - goal|: fooled by light by construction."""
            context_size, len_traj_pred = 5, 5

            def predict(self, obs_u8, goal_u8, goal_obs):
                cur = obs_u8[goal_obs, -1].astype(np.float32)
                d = np.abs(cur - goal_u8.astype(np.float32)).mean((1, 2, 3))
                return d, np.zeros((len(goal_obs), 5, 4), np.float32)

        out = evaluation.evaluate(PixelPredictor(), data, sampler, ev, pixel_baseline=True,
                                    relight=(1.0, 3.0, 1))
        rel = out.get("goal_relit", {})
        check({"stops", "noise", "scores", "pixel_baseline", "pairwise_acc_drop"} <= set(rel),
              "evaluate: goal_relit with its scores, pixel baseline and drop")
        a = out["scores"]["all"]["pairwise_acc"]
        b = rel["scores"]["all"]["pairwise_acc"]
        check(math.isclose(rel["pairwise_acc_drop"], a - b) and
              math.isclose(a, out["pixel_baseline"]["all"]["pairwise_acc"]) and
              math.isclose(b, rel["pixel_baseline"]["all"]["pairwise_acc"]),
              "the relit figure is the same pairs with the goals relit")
        check(b < a, f"a pixel-difference distance loses accuracy under relit goals ({a:.3f} -> "
                     f"{b:.3f})")


def main() -> int:
    for t in (test_draws, test_apply, test_input_maker, test_relight_goals, test_eval_relit):
        t()
    print("FAILED: " + str(len(FAILURES)) if FAILURES else "all passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
