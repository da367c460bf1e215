#!/usr/bin/python3
"""Train a GNM (gnm_model.GNM) on datasets in the authors' format, on CPU, and export a bundle.

    train.py --data DATA [--data DATA2 ...] [--datasets a,b] --out-dir RUN
             [--width 0.5 --last-channel 512 --encoding-size 512] [--batch 64] [--lr 5e-4]
             [--lr-decay none|cosine] [--epochs N | --steps N | --time-budget-min M]
             [--no-context] [--unnormalised] [--augment] [--flip] [--turn-weight W]
             [--resume | --init-from CKPT] [--seed S] [--threads 2]

The recipe is the authors' (GNM_FACTS.md, "Training data and training"): observation = current
frame + 5 context frames; goals 0..20 samples ahead in the same trajectory (label = offset) or a
frame of another trajectory (label 20); actions = the next 5 ego-frame waypoints (x, y, cos, sin),
x, y divided by metric_waypoint_spacing; loss = alpha * 0.01 * MSE(distance) + (1 - alpha) *
MSE(actions), the action term only on goals 2..10 ahead; alpha 0.5; Adam, lr 5e-4. Sampling and
labels live in gnm_dataset.py, scores in eval_offline.py.

CPU choices (measured with bench_train_step.py, batch 64, 2 threads): channels_last memory
format (1.5-1.8x faster than NCHW); width 0.5 / last conv 512 / encodings 512 by default (2.2 M
parameters, 1.8x faster a step than the official width-1.0 network, ~0.3 s a step on idle cores
per the trial in GNM_FACTS.md, ~10k steps an hour); OpenMP threads that sleep when idle
(--omp-wait passive: 5-9x faster than the default spin policy when other jobs share the cores).

An epoch is one pass over every observation of the train split (one random goal each). Every
step's randomness is derived from (seed, step), so a resumed run continues exactly where it
stopped. Outputs in --out-dir:

    checkpoint_latest.pth   this project's checkpoint format (gnm_checkpoint.py), with the
                            optimizer state; written each epoch, every --checkpoint-min minutes,
                            on Ctrl-C and at the end. --keep-epochs adds checkpoint_epochNNN.pth.
    log.jsonl               one JSON object a line: {"type": "train", ...} every --log-every
                            steps, {"type": "eval", ...} after each evaluation, "start" / "end".
    NAME.pth                the final weights without optimizer state (~9 MB at the default
                            width): keep them beside the bundle for --init-from.
    NAME.yaml/.obs.onnx/.goal.onnx   the bundle (export_gnm.py), unless --no-export.
                            NAME is --export, default OUT_DIR/gnm.

Exit codes: 0 done, 1 export failed, 2 bad input (one line on stderr), 130 interrupted (a
checkpoint was written; rerun with --resume).
"""

import argparse
import datetime
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from typing import Any, Dict, Optional, Sequence

import numpy as np

import gnm_dataset
import gnm_preprocess

HERE = os.path.dirname(os.path.abspath(__file__))
LATEST = "checkpoint_latest.pth"
LOG = "log.jsonl"


class InputError(ValueError):
    """Bad command-line input or incompatible checkpoint: exit 2."""


# ----------------------------------------------------------------------------------------------
# arguments

class _HelpFormatter(argparse.RawDescriptionHelpFormatter,
                     argparse.ArgumentDefaultsHelpFormatter):
    """Show a default only where there is one and the help text does not already say it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False) or "default" in text or action.nargs == 0:
            return text
        return super()._get_help_string(action)


EPILOG = """examples:
  a run on every dataset of DATA, one hour on 2 cores, with the CPU recipe:
    train.py --data DATA --out-dir runs/gnm --time-budget-min 55 --lr-decay cosine \\
        --augment --turn-weight 2
  continue it after an interruption (same command plus --resume), or from its weights:
    train.py ... --resume            train.py ... --init-from runs/gnm/checkpoint_latest.pth
  paper ablations (same steps, same test split): --no-context, --unnormalised,
  one robot only: --datasets NAME"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        description="Train a GNM on CPU with the authors' sampling and loss, checkpoint, "
                    "evaluate on the test split, and export a model bundle.",
        formatter_class=_HelpFormatter, epilog=EPILOG)
    g = p.add_argument_group("data")
    g.add_argument("--data", action="append", required=True, metavar="DATA",
                   help="folder with data_config.yaml (or the yaml itself); repeatable")
    g.add_argument("--datasets", type=lambda s: [x for x in s.split(",") if x], default=None,
                   help="comma-separated dataset names to train on (default: all)")
    g.add_argument("--train-split", default="train", help="split used for training")
    g.add_argument("--test-split", default="test", help="split used for the scores")
    g.add_argument("--image-size", type=gnm_dataset.parse_image_size, default=None,
                   help="WIDTHxHEIGHT of the network input (default 85x64, or --init-from's)")
    g.add_argument("--on-bad-data", choices=gnm_dataset.BAD_DATA_CHOICES, default="stop",
                   help="skip bad trajectories with a warning, or stop with an error")
    g.add_argument("--cache-dir", default="auto",
                   help="decoded-frame cache ('auto': DATA/.gnm_cache; 'none' disables)")
    g.add_argument("--dataset-balance", choices=("proportional", "sqrt", "equal"),
                   default="proportional",
                   help="how often each dataset is sampled: in proportion to its observations "
                        "(the authors' concatenation), to their square root, or equally")
    g.add_argument("--cross-view-prob", type=float, default=0.5,
                   help="share of positive samples whose observation and goal come from two "
                        "camera mounts, where the data has a second view (view/; default 0.5)")
    g.add_argument("--negative-prob", type=float, default=0.05,
                   help="probability that a sample's goal is a negative (another trajectory)")
    g = p.add_argument_group("model")
    g.add_argument("--width", type=float, default=0.5, help="MobileNetV2 width multiplier")
    g.add_argument("--last-channel", type=int, default=512,
                   help="channels of the last 1x1 conv (official: 1280)")
    g.add_argument("--encoding-size", type=int, default=512,
                   help="obs / goal encoding and goal hidden size (official: 1024)")
    g.add_argument("--context-size", type=int, default=5, help="past frames besides the current")
    g.add_argument("--no-context", action="store_true",
                   help="ablation: context_size 0 (the current frame only)")
    g.add_argument("--len-traj-pred", type=int, default=5, help="waypoints predicted")
    g.add_argument("--unnormalised", action="store_true",
                   help="ablation: waypoints in metres instead of units of "
                        "metric_waypoint_spacing")
    g.add_argument("--init-from", default=None, metavar="CKPT",
                   help="start from these weights (any checkpoint gnm_checkpoint reads; its "
                        "architecture wins over --width etc.); fresh optimizer and schedule")
    g = p.add_argument_group("optimisation")
    g.add_argument("--batch", type=int, default=64, help="batch size")
    g.add_argument("--lr", type=float, default=5e-4, help="Adam learning rate")
    g.add_argument("--lr-decay", choices=("none", "cosine"), default="none",
                   help="cosine: decay to --lr-final-frac * lr over the run (by step or time)")
    g.add_argument("--lr-final-frac", type=float, default=0.02,
                   help="final lr as a fraction of --lr for --lr-decay cosine")
    g.add_argument("--alpha", type=float, default=0.5,
                   help="loss = alpha * 0.01 * dist MSE + (1 - alpha) * action MSE")
    g.add_argument("--augment", action="store_true",
                   help="colour jitter and small random crops, the same for all frames of a "
                        "sample")
    g.add_argument("--flip", action="store_true",
                   help="mirror half the samples left-right (y and sin negated); not in the "
                        "paper: doubles turning data for the waypoint head")
    g.add_argument("--turn-weight", type=float, default=1.0,
                   help="action-loss weight of samples whose final heading turns > "
                        "--turn-deg (1 = off)")
    g.add_argument("--turn-deg", type=float, default=15.0, help="turn threshold in degrees")
    g = p.add_argument_group("length (the first limit reached stops; default --epochs 30)")
    g.add_argument("--epochs", type=int, default=None,
                   help="passes over the train split (30 when no limit is given)")
    g.add_argument("--steps", type=int, default=None, help="optimizer steps in total")
    g.add_argument("--time-budget-min", type=float, default=None,
                   help="minutes of training (steps and evaluations; counted across resumes)")
    g.add_argument("--session-steps", type=int, default=None,
                   help="stop this invocation after this many steps with a checkpoint and no "
                        "export, as if interrupted (split a long run into sittings; continue "
                        "with --resume)")
    g.add_argument("--session-min", type=float, default=None,
                   help="the same, after this many minutes of this invocation")
    g = p.add_argument_group("run")
    g.add_argument("--out-dir", required=True, help="checkpoints, log and bundle go here")
    g.add_argument("--resume", action="store_true",
                   help="continue from OUT_DIR/checkpoint_latest.pth (weights, optimizer, step)")
    g.add_argument("--seed", type=int, default=0, help="seed of init, sampling, augmentation")
    g.add_argument("--threads", type=int, default=2, help="torch CPU threads")
    g.add_argument("--omp-wait", choices=("passive", "active", "default"), default="passive",
                   help="OpenMP idle-thread policy (OMP_WAIT_POLICY); passive is much faster "
                        "on cores shared with other jobs (an OMP_WAIT_POLICY in the "
                        "environment wins)")
    g.add_argument("--no-channels-last", action="store_true",
                   help="use NCHW memory format (slower on CPU; for comparison)")
    g.add_argument("--log-every", type=int, default=50, help="steps between train log lines")
    g.add_argument("--checkpoint-min", type=float, default=10.0,
                   help="also checkpoint every this many minutes")
    g.add_argument("--keep-epochs", action="store_true",
                   help="keep a checkpoint_epochNNN.pth per epoch")
    g.add_argument("--eval-every", type=int, default=1, help="evaluate every N epochs (0: only "
                   "at the end)")
    g.add_argument("--eval-min", type=float, default=0.0,
                   help="also evaluate every this many minutes (0: off)")
    g.add_argument("--eval-obs", type=int, default=200,
                   help="test observations per evaluation (each with goals 0..20 + negatives)")
    g.add_argument("--eval-train-obs", type=int, default=0,
                   help="also score this many train observations (train/test gap)")
    g.add_argument("--no-eval", action="store_true", help="no test split, no scores")
    g.add_argument("--export", default=None, metavar="NAME",
                   help="bundle path prefix (default OUT_DIR/gnm)")
    g.add_argument("--no-export", action="store_true", help="do not export a bundle at the end")
    return p


def check_args(args) -> None:
    if args.resume and args.init_from:
        raise InputError("--resume and --init-from exclude each other")
    for name in ("batch", "threads", "log_every", "len_traj_pred", "last_channel",
                 "encoding_size"):
        if getattr(args, name) < 1:
            raise InputError(f"--{name.replace('_', '-')} must be >= 1")
    if args.context_size < 0:
        raise InputError("--context-size must be >= 0")
    for name in ("epochs", "steps", "session_steps"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise InputError(f"--{name} must be >= 1")
    if args.time_budget_min is not None and args.time_budget_min <= 0:
        raise InputError("--time-budget-min must be > 0")
    if not (0.0 <= args.alpha <= 1.0):
        raise InputError("--alpha must be in [0, 1]")
    if not (0.0 <= args.negative_prob < 1.0):
        raise InputError("--negative-prob must be in [0, 1)")
    if not (0.0 <= args.cross_view_prob <= 1.0):
        raise InputError("--cross-view-prob must be in [0, 1]")
    if not (args.lr > 0 and 0.0 <= args.lr_final_frac <= 1.0):
        raise InputError("--lr must be > 0 and --lr-final-frac in [0, 1]")
    if args.width <= 0 or args.turn_weight <= 0:
        raise InputError("--width and --turn-weight must be > 0")
    if args.epochs is None and args.steps is None and args.time_budget_min is None:
        args.epochs = 30
    if args.no_context:
        args.context_size = 0


# ----------------------------------------------------------------------------------------------
# model, checkpoints

def build_model(args, torch, gnm_model):
    """(model, init record); architecture from --init-from's checkpoint or from the flags."""
    if args.init_from:
        import gnm_checkpoint
        try:
            loaded = gnm_checkpoint.load_checkpoint(args.init_from)
        except gnm_checkpoint.CheckpointError as e:
            raise InputError(str(e)) from None
        cfg = loaded.config
        if args.no_context and cfg["context_size"] != 0:
            raise InputError(f"{args.init_from}: context_size {cfg['context_size']}, but "
                             "--no-context asks for 0")
        if loaded.data.get("image_size") and args.image_size is None:
            args.image_size = tuple(loaded.data["image_size"])
        if "waypoints_normalised" in loaded.data and \
                bool(loaded.data["waypoints_normalised"]) == bool(args.unnormalised):
            print(f"warning: {args.init_from} was trained with waypoints_normalised="
                  f"{loaded.data['waypoints_normalised']}", file=sys.stderr)
        args.context_size = cfg["context_size"]
        args.len_traj_pred = cfg["len_traj_pred"]
        model = loaded.model.train()
        return model, {"init_from": os.path.abspath(args.init_from),
                       "init_format": loaded.source_format}
    torch.manual_seed(args.seed)
    model = gnm_model.GNM(context_size=args.context_size, len_traj_pred=args.len_traj_pred,
                          obs_encoding_size=args.encoding_size,
                          goal_encoding_size=args.encoding_size, width=args.width,
                          last_channel=args.last_channel, goal_hidden_size=args.encoding_size)
    return model, {}


def read_latest(out_dir: str, torch) -> Dict[str, Any]:
    path = os.path.join(out_dir, LATEST)
    if not os.path.isfile(path):
        raise InputError(f"{path}: no checkpoint to resume from (run without --resume first)")
    try:
        ckpt = torch.load(path, map_location="cpu")   # our own file; torch 1.13 weights_only
        # cannot read Python floats (BINFLOAT), so the full unpickler is used
    except Exception as e:  # torch raises many kinds on a damaged file
        raise InputError(f"{path}: cannot be read ({str(e).splitlines()[0][:200]})") from None
    if not isinstance(ckpt, dict) or ckpt.get("format") != "gnm-project" or \
            "optimizer_state" not in ckpt:
        raise InputError(f"{path}: not a resumable gnm-project checkpoint (no optimizer state)")
    return ckpt


def git_commit() -> Optional[str]:
    try:
        out = subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=10)
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


# ----------------------------------------------------------------------------------------------
# batches

class InputMaker:
    """Batch indices -> network tensors (obs [B, 3(k+1), H, W], goal [B, 3, H, W]) + labels.

    Works in NHWC ([B, H, W, 3F], frames on the channel axis) so that the channels_last
    tensors the network wants are views, not copies.
    """

    def __init__(self, frames: np.ndarray, args, torch) -> None:
        self.frames = frames
        self.torch = torch
        self.augment = args.augment
        self.flip = args.flip
        self.turn_weight = args.turn_weight
        self.channels_last = not args.no_channels_last

    def __call__(self, batch: gnm_dataset.Batch, rng: np.random.Generator):
        import eval_offline
        torch = self.torch
        frames = self.frames[batch.frame_index]                       # [B, F, H, W, 3] uint8
        obs = eval_offline.frames_to_nhwc(frames[:, :-1])              # [B, H, W, 3(k+1)]
        goal = eval_offline.frames_to_nhwc(frames[:, -1:])             # [B, H, W, 3]
        actions = batch.actions.copy()
        b = len(frames)
        jitter = self._colour_jitter(rng, b) if self.augment else None
        for x in (obs, goal):
            f = x.shape[-1] // 3
            if jitter is None:
                scale, bias = eval_offline.normalisation_affine(f)
            else:
                scale, bias = (v.repeat(1, 1, 1, f) for v in jitter)
            torch.addcmul(bias, x, scale, out=x)
            if jitter is not None:
                lo, hi = self._bounds(f)
                torch.maximum(x, lo, out=x)
                torch.minimum(x, hi, out=x)
        if self.augment:
            self._random_crop(rng, obs, goal)
        if self.flip:
            flip = rng.random(b) < 0.5
            if flip.any():
                idx = torch.from_numpy(np.flatnonzero(flip))
                for x in (obs, goal):
                    x[idx] = x[idx].flip(2)
                actions[flip, :, 1] *= -1
                actions[flip, :, 3] *= -1
        weight = np.where(batch.turning, self.turn_weight, 1.0).astype(np.float32)
        return (eval_offline.nhwc_to_network(obs, self.channels_last),
                eval_offline.nhwc_to_network(goal, self.channels_last),
                torch.from_numpy(batch.distance), torch.from_numpy(actions),
                torch.from_numpy(batch.action_mask * weight))

    def _bounds(self, frames: int):
        """Normalised values of pixel 0 and 255 per channel: jittered colours saturate there."""
        mean = np.tile(gnm_preprocess.IMAGENET_MEAN, frames)
        std = np.tile(gnm_preprocess.IMAGENET_STD, frames)
        return (self.torch.from_numpy((-mean / std).astype(np.float32)),
                self.torch.from_numpy(((1 - mean) / std).astype(np.float32)))

    def _colour_jitter(self, rng, b: int):
        """Per-sample (scale, bias) [B, 1, 1, 3] folding a colour jitter into the ImageNet
        normalisation: brightness x0.8..1.2, contrast x0.8..1.2 about mid-grey, and a colour
        cast (per-channel gain x0.9..1.1), the same for every frame of the sample.

        Diagonal in colour so that it costs one multiply-add over the batch, like the plain
        normalisation: on x = v / 255 it is x' = g * (b * c * x + (1 - c) / 2), then clamped
        to [0, 1] (as a camera saturates).
        """
        torch = self.torch
        bright = rng.uniform(0.8, 1.2, (b, 1))
        contrast = rng.uniform(0.8, 1.2, (b, 1))
        gain = rng.uniform(0.9, 1.1, (b, 3))
        mul = gain * bright * contrast / 255.0                          # on raw v
        add = gain * (1 - contrast) * 0.5
        mean = np.asarray(gnm_preprocess.IMAGENET_MEAN)
        std = np.asarray(gnm_preprocess.IMAGENET_STD)
        s = torch.from_numpy((mul / std).astype(np.float32)).view(b, 1, 1, 3)
        o = torch.from_numpy(((add - mean) / std).astype(np.float32)).view(b, 1, 1, 3)
        return s, o

    def _random_crop(self, rng, obs, goal) -> None:
        """In place, on half the samples: a crop of 85..100% of the image at a random place,
        resized back (bilinear), identical for all frames of a sample."""
        torch = self.torch
        import torch.nn.functional as F
        b, h, w = obs.shape[:3]
        crop = np.flatnonzero(rng.random(b) < 0.5)
        if not len(crop):
            return
        n = len(crop)
        scale = rng.uniform(0.85, 1.0, n)
        theta = np.zeros((n, 2, 3), np.float32)
        theta[:, 0, 0] = scale
        theta[:, 1, 1] = scale
        theta[:, 0, 2] = rng.uniform(-1, 1, n) * (1 - scale)
        theta[:, 1, 2] = rng.uniform(-1, 1, n) * (1 - scale)
        idx = torch.from_numpy(crop)
        for x in (obs, goal):
            c = x.shape[3]
            grid = F.affine_grid(torch.from_numpy(theta), [n, c, h, w], align_corners=False)
            out = F.grid_sample(x[idx].permute(0, 3, 1, 2), grid, mode="bilinear",
                                padding_mode="border", align_corners=False)
            x[idx] = out.permute(0, 2, 3, 1)


def gnm_loss(model, obs, goal, dist, actions, weight, alpha: float, F):
    """(total, dist MSE, action MSE): the authors' loss; action term weighted by mask * weight."""
    dist_pred, act_pred = model(obs, goal)
    dist_loss = F.mse_loss(dist_pred[:, 0], dist)
    per_sample = ((act_pred - actions) ** 2).mean(dim=(1, 2))
    total_w = weight.sum()
    action_loss = (per_sample * weight).sum() / total_w.clamp(min=1e-6)
    loss = alpha * 0.01 * dist_loss + (1.0 - alpha) * action_loss
    return loss, dist_loss, action_loss


# ----------------------------------------------------------------------------------------------
# main loop

class Logger:
    def __init__(self, path: str) -> None:
        self.f = open(path, "a", encoding="utf-8")

    def write(self, record: Dict[str, Any]) -> None:
        record = {"time": datetime.datetime.now(datetime.timezone.utc).strftime(
            "%Y-%m-%dT%H:%M:%SZ"), **record}
        self.f.write(json.dumps(record, default=_json_default) + "\n")
        self.f.flush()


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return str(value)


def data_mixture(data: gnm_dataset.SplitData) -> str:
    return (f"{len(data.specs)} dataset(s), {len(data.trajectories)} trajectories, "
            f"{data.num_frames} frames ({data.split} split): {data.describe()}")


def eval_line(tag: str, r: Dict[str, Any]) -> str:
    def f(key, fmt="{:.3f}"):
        v = r.get(key)
        return fmt.format(v) if isinstance(v, (int, float)) else "-"
    return (f"{tag}: pairwise {f('pairwise_acc')} (far {f('pairwise_acc_far')}, neg "
            f"{f('pairwise_acc_negative')}), spearman {f('spearman_per_obs')}, waypoint cos "
            f"{f('waypoint_cos_sim')}, endpoint err {f('endpoint_error')} (straight "
            f"{f('straight_endpoint_error')}; turns {f('endpoint_error_turns')} vs "
            f"{f('straight_endpoint_error_turns')})")


def set_omp_wait_policy(policy: str) -> None:
    """OMP_WAIT_POLICY for torch's OpenMP threads; must run before torch is imported.

    "passive" (the default) makes idle threads sleep instead of spinning. On 2 cores shared with
    compilers, spinning threads steal the CPU the working thread needs: measured here, a
    width-0.5 step took 1.5 s passive vs 4.0 s with the default policy (load ~6), and 1.9 s vs
    31 s with ACTIVE (load ~10). An OMP_WAIT_POLICY already in the environment wins.
    """
    if policy != "default" and "OMP_WAIT_POLICY" not in os.environ:
        if "torch" in sys.modules:
            print("warning: torch already imported; --omp-wait has no effect", file=sys.stderr)
        os.environ["OMP_WAIT_POLICY"] = policy.upper()


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    set_omp_wait_policy(args.omp_wait)
    command = " ".join(shlex.quote(a) for a in ([sys.argv[0]] + list(
        sys.argv[1:] if argv is None else argv)))
    try:
        check_args(args)
        return run(args, command)
    except (InputError, gnm_dataset.DataError) as e:
        print(f"train: error: {e}", file=sys.stderr)
        return 2


def run(args, command: str) -> int:
    wall_start = time.time()
    import torch
    import torch.nn.functional as F
    import eval_offline
    import gnm_checkpoint
    import gnm_model

    torch.set_num_threads(args.threads)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:
        pass
    os.makedirs(args.out_dir, exist_ok=True)
    resume = read_latest(args.out_dir, torch) if args.resume else None

    if resume:
        model = gnm_model.GNM(**resume["config"])
        model.load_state_dict(resume["model_state"])
        args.context_size = model.context_size
        args.len_traj_pred = model.len_traj_pred
        args.image_size = tuple(resume["data"]["image_size"])
        args.unnormalised = not resume["data"].get("waypoints_normalised", True)
        init_record = {k: v for k, v in resume["training"].items()
                       if k in ("init_from", "init_format")}
    else:
        model, init_record = build_model(args, torch, gnm_model)
    image_size = tuple(args.image_size or (85, 64))
    preprocess = gnm_preprocess.CROP_4_3_BICUBIC
    cache_dir = None if args.cache_dir == "none" else args.cache_dir

    specs = gnm_dataset.load_specs(args.data, args.datasets)
    need = max(gnm_dataset.min_trajectory_length(args.context_size, args.len_traj_pred, s)
               for s in specs)
    train_data = gnm_dataset.load_split(specs, args.train_split, image_size, preprocess,
                                        args.on_bad_data, min_length=need, cache_dir=cache_dir,
                                        threads=args.threads)
    normalised = not args.unnormalised
    sampler = gnm_dataset.Sampler(train_data, args.context_size, args.len_traj_pred, normalised,
                                  args.negative_prob, turn_threshold_deg=args.turn_deg,
                                  cross_view_prob=args.cross_view_prob)
    evals = []
    if not args.no_eval:
        need_eval = max(gnm_dataset.min_trajectory_length(
            max(args.context_size, gnm_dataset.EVAL_MIN_HISTORY), args.len_traj_pred, s)
            for s in specs)
        test_data = gnm_dataset.load_split(train_data.specs, args.test_split, image_size,
                                           preprocess, args.on_bad_data, min_length=need_eval,
                                           cache_dir=cache_dir, threads=args.threads)
        ts = gnm_dataset.Sampler(test_data, args.context_size, args.len_traj_pred, normalised,
                                 min_history=gnm_dataset.EVAL_MIN_HISTORY)
        evals.append(("test", test_data, ts, gnm_dataset.build_eval_set(ts, args.eval_obs)))
        if (ts.traj_view >= 0).any():     # distances across two camera mounts, scored apart
            evals.append(("test_cross_view", test_data, ts,
                          gnm_dataset.build_eval_set(ts, args.eval_obs, cross_view=True)))
    if args.eval_train_obs > 0:
        tr = gnm_dataset.Sampler(train_data, args.context_size, args.len_traj_pred, normalised,
                                 min_history=gnm_dataset.EVAL_MIN_HISTORY)
        evals.append(("train", train_data, tr,
                      gnm_dataset.build_eval_set(tr, args.eval_train_obs, seed=4321)))

    channels_last = not args.no_channels_last
    if channels_last:
        model = model.to(memory_format=torch.channels_last)
    model.train()
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    step, elapsed = 0, 0.0
    if resume:
        optimizer.load_state_dict(resume["optimizer_state"])
        step = int(resume["training"].get("step", 0))
        elapsed = float(resume["training"].get("elapsed_s", 0.0))

    steps_per_epoch = max(1, len(sampler) // args.batch)
    sample_p = dataset_sampling(sampler, args.dataset_balance)
    limits = []
    if args.epochs is not None:
        limits.append(args.epochs * steps_per_epoch)
    if args.steps is not None:
        limits.append(args.steps)
    max_steps = min(limits) if limits else None
    budget_s = args.time_budget_min * 60.0 if args.time_budget_min else None
    session_start_step, session_start = step, time.time()

    spacing = {s.name: s.metric_waypoint_spacing for s in train_data.specs}
    frames_per = np.bincount(train_data.frame_dataset, minlength=len(train_data.specs))
    mean_spacing = float(np.average([s.metric_waypoint_spacing for s in train_data.specs],
                                    weights=frames_per))
    mixture = data_mixture(train_data)
    data_record = {
        "datasets": [s.name for s in train_data.specs],
        "data_mixture": mixture,
        "metric_waypoint_spacing": round(mean_spacing, 6),
        "metric_waypoint_spacing_per_dataset": spacing,
        "dataset_settings": {s.name: s.record() for s in train_data.specs},
        "frame_rate": sorted({s.frame_rate for s in train_data.specs}),
        "waypoints_normalised": normalised,
        "train_split": args.train_split,
        "test_split": None if args.no_eval else args.test_split,
        "train_trajectories": len(train_data.trajectories),
        "train_frames": train_data.num_frames,
        "data_config": [os.path.abspath(d) for d in args.data],
    }
    logger = Logger(os.path.join(args.out_dir, LOG))
    n_params = gnm_model.count_trainable_parameters(model)
    print(f"model: width {model.width}, last conv {model.last_channel}, encodings "
          f"{model.obs_encoding_size}/{model.goal_encoding_size}, context {model.context_size}, "
          f"{n_params:,} parameters; {len(sampler)} train observations, {steps_per_epoch} "
          f"steps/epoch at batch {args.batch}; "
          f"{'resuming at step ' + str(step) if resume else 'starting'}", flush=True)
    logger.write({"type": "start", "command": command, "step": step, "parameters": n_params,
                  "config": model.config(), "data": data_record, "resumed": bool(resume)})

    last_eval: Dict[str, Any] = dict(resume["training"].get("last_eval") or {}) if resume else {}
    state = {"loss": None, "dist_loss": None, "action_loss": None}

    def progress() -> float:
        fr = []
        if max_steps:
            fr.append(step / max_steps)
        if budget_s:
            fr.append(elapsed / budget_s)
        return min(1.0, max(fr)) if fr else 0.0

    def lr_now() -> float:
        if args.lr_decay == "none":
            return args.lr
        c = 0.5 * (1.0 + math.cos(math.pi * progress()))
        return args.lr * (args.lr_final_frac + (1.0 - args.lr_final_frac) * c)

    def save(extra_name: Optional[str] = None, weights_only_path: Optional[str] = None) -> str:
        training = {
            "epoch": step // steps_per_epoch, "step": step, "steps_per_epoch": steps_per_epoch,
            "elapsed_s": round(elapsed, 1), "elapsed_min": round(elapsed / 60.0, 2),
            "lr": lr_now(), "batch": args.batch, "seed": args.seed, "threads": args.threads,
            "alpha": args.alpha, "augment": args.augment, "flip": args.flip,
            "turn_weight": args.turn_weight, "negative_prob": args.negative_prob,
            "dataset_balance": args.dataset_balance,
            "lr_decay": args.lr_decay, "base_lr": args.lr, "channels_last": channels_last,
            "command": command, "git_commit": git_commit(),
            "torch_version": str(torch.__version__), **init_record,
        }
        for key in ("loss", "dist_loss", "action_loss"):
            if state[key] is not None:
                training[f"train_{key}"] = round(float(state[key]), 5)
        if last_eval:
            training["last_eval"] = last_eval
        if weights_only_path:
            gnm_checkpoint.save_project_checkpoint(weights_only_path, model,
                                                   image_size=image_size, preprocess=preprocess,
                                                   data=data_record, training=training)
            return weights_only_path
        path = os.path.join(args.out_dir, LATEST)
        gnm_checkpoint.save_project_checkpoint(path, model, image_size=image_size,
                                               preprocess=preprocess, data=data_record,
                                               training=training, optimizer=optimizer)
        if extra_name:
            gnm_checkpoint.save_project_checkpoint(
                os.path.join(args.out_dir, extra_name), model, image_size=image_size,
                preprocess=preprocess, data=data_record, training=training,
                optimizer=optimizer)
        return path

    def run_evals() -> None:
        nonlocal last_eval
        for tag, data, smp, ev in evals:
            pred = eval_offline.TorchPredictor(model, channels_last)
            r = eval_offline.evaluate(pred, data, smp, ev)
            overall = r["scores"]["all"]
            print(f"[step {step}, {elapsed / 60:.1f} min] " + eval_line(tag, overall), flush=True)
            logger.write({"type": "eval", "split": tag, "step": step,
                          "epoch": step // steps_per_epoch, "elapsed_min": elapsed / 60.0,
                          "eval_seconds": r["eval_seconds"], "scores": r["scores"]})
            last_eval[tag] = {k: (round(v, 4) if isinstance(v, float) else v)
                              for k, v in overall.items()}
            last_eval[tag]["step"] = step
        model.train()

    interrupted = {"flag": False}

    def on_signal(signum, _frame):
        interrupted["flag"] = True
    old_term = signal.signal(signal.SIGTERM, on_signal)

    maker = InputMaker(train_data.frames, args, torch)
    sums = np.zeros(3)
    count = 0
    t_log = time.time()
    last_ckpt = elapsed
    last_eval_t = elapsed
    epoch_perm = (-1, None)
    try:
        while True:
            if max_steps is not None and step >= max_steps:
                break
            if budget_s is not None and elapsed >= budget_s:
                break
            if interrupted["flag"]:
                raise KeyboardInterrupt
            if (args.session_steps is not None
                    and step - session_start_step >= args.session_steps) or \
                    (args.session_min is not None
                     and time.time() - session_start >= args.session_min * 60):
                path = save()
                logger.write({"type": "session_end", "step": step,
                              "elapsed_min": elapsed / 60.0})
                print(f"session over at step {step}: wrote {path}; continue with the same "
                      "command plus --resume", flush=True)
                return 0
            t0 = time.time()
            epoch, pos = divmod(step, steps_per_epoch)
            if epoch_perm[0] != epoch:
                epoch_rng = np.random.default_rng([args.seed, 7, epoch])
                if sample_p is None:
                    epoch_perm = (epoch, epoch_rng.permutation(len(sampler)))
                else:
                    epoch_perm = (epoch, epoch_rng.choice(len(sampler), len(sampler), p=sample_p))
            ids = epoch_perm[1][pos * args.batch:(pos + 1) * args.batch]
            rng = np.random.default_rng([args.seed, 11, step])
            obs, goal, dist, actions, weight = maker(sampler.make_batch(ids, rng), rng)
            for group in optimizer.param_groups:
                group["lr"] = lr_now()
            loss, dl, al = gnm_loss(model, obs, goal, dist, actions, weight, args.alpha, F)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            step += 1
            elapsed += time.time() - t0
            sums += (float(loss), float(dl), float(al))
            count += 1
            state.update(loss=float(loss), dist_loss=float(dl), action_loss=float(al))
            if step % args.log_every == 0 or step == max_steps:
                now = time.time()
                means = sums / max(count, 1)
                rec = {"type": "train", "step": step, "epoch": step // steps_per_epoch,
                       "loss": means[0], "dist_loss": means[1], "action_loss": means[2],
                       "lr": lr_now(), "step_s": (now - t_log) / max(count, 1),
                       "elapsed_min": elapsed / 60.0}
                print(f"step {step} epoch {rec['epoch']}: loss {means[0]:.4f} (dist "
                      f"{means[1]:.3f}, action {means[2]:.4f}), lr {rec['lr']:.2e}, "
                      f"{rec['step_s']:.3f} s/step, {elapsed / 60:.1f} min", flush=True)
                logger.write(rec)
                sums[:] = 0
                count = 0
                t_log = now
            end_of_epoch = step % steps_per_epoch == 0
            te = time.time()
            if end_of_epoch and args.eval_every > 0 and (step // steps_per_epoch) % \
                    args.eval_every == 0 and evals:
                run_evals()
                last_eval_t = elapsed
            elif args.eval_min > 0 and elapsed - last_eval_t >= args.eval_min * 60 and evals:
                run_evals()
                last_eval_t = elapsed
            if end_of_epoch:
                save(f"checkpoint_epoch{step // steps_per_epoch:03d}.pth"
                     if args.keep_epochs else None)
                last_ckpt = elapsed
            elif elapsed - last_ckpt >= args.checkpoint_min * 60:
                save()
                last_ckpt = elapsed
            elapsed += time.time() - te
            t_log += time.time() - te
    except KeyboardInterrupt:
        path = save()
        logger.write({"type": "interrupted", "step": step, "elapsed_min": elapsed / 60.0})
        print(f"interrupted at step {step}: wrote {path}; continue with the same command plus "
              "--resume", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, old_term)

    if evals and not (last_eval.get("test", {}).get("step") == step):
        run_evals()
    path = save()
    wall = (time.time() - wall_start) / 60
    print(f"done: {step} steps, {elapsed / 60:.1f} min of training ({wall:.1f} min wall in "
          f"this run, data loading included); wrote {path}", flush=True)
    rc = 0
    bundle = args.export or os.path.join(args.out_dir, "gnm")
    bundle = bundle[:-5] if bundle.endswith(".yaml") else bundle
    # the weights to keep beside the bundle (no optimizer state: a third of the size), so a
    # later run can continue from them with --init-from
    weights = save(weights_only_path=f"{bundle}.pth")
    print(f"weights: {weights}", flush=True)
    if not args.no_export:
        rc = export_bundle(weights, bundle, mean_spacing, mixture, args.threads)
        if rc != 0:
            print(f"train: error: export_gnm.py failed (exit {rc}); the checkpoint {path} "
                  "is kept", file=sys.stderr)
            rc = 1
    logger.write({"type": "end", "step": step, "elapsed_min": elapsed / 60.0,
                  "wall_min_this_run": (time.time() - wall_start) / 60.0,
                  "checkpoint": path, "weights": weights,
                  "bundle": f"{bundle}.yaml" if rc == 0 and not args.no_export else None,
                  "last_eval": last_eval})
    return rc


def dataset_sampling(sampler: gnm_dataset.Sampler, balance: str) -> Optional[np.ndarray]:
    """Per-observation sampling probabilities for --dataset-balance (None: a plain shuffle).

    Dataset d gets a share proportional to n_d ** a of the draws, a = 1 / 0.5 / 0 for
    proportional / sqrt / equal; an epoch is then len(sampler) draws with replacement.
    """
    if balance == "proportional":
        return None
    ds = sampler.traj_ds[sampler.sample_traj]
    counts = np.bincount(ds).astype(np.float64)
    power = 0.5 if balance == "sqrt" else 0.0
    share = np.where(counts > 0, counts ** power, 0.0)
    share /= share.sum()
    p = share[ds] / counts[ds]
    return p / p.sum()


def export_bundle(checkpoint: str, name: str, spacing: float, mixture: str,
                  threads: int) -> int:
    """Run export_gnm.py in this process: the bundle plus the OpenCV parity check."""
    import export_gnm
    argv = [checkpoint, "--out", name, "--metric-waypoint-spacing", f"{spacing:.6g}",
            "--data-mixture", mixture, "--threads", str(threads)]
    print("export: export_gnm.py " + " ".join(shlex.quote(a) for a in argv), flush=True)
    return export_gnm.main(argv)


if __name__ == "__main__":
    sys.exit(main())
