#!/usr/bin/python3
"""Train a GNM (gnm_model.GNM) on datasets in the authors' format, on CPU or GPUs; export a bundle.

    train.py --data DATA [--data DATA2 ...] [--datasets a,b] --out-dir RUN
             [--width 0.5 --last-channel 512 --encoding-size 512] [--batch 64] [--lr 5e-4]
             [--lr-decay none|cosine] [--epochs N | --steps N | --time-budget-min M]
             [--no-context] [--unnormalised] [--augment [--light-augment independent|shared]]
             [--flip] [--turn-weight W]
             [--resume [RUN_DIR] | --init-from CKPT] [--seed S] [--threads 2]
             [--device auto|cpu|cuda[:N]] [--amp] [--workers N] [--checkpoint-every N]
    gnm_torchrun.py --nproc_per_node N [--nnodes M --rdzv_backend c10d
             --rdzv_endpoint HOST:PORT] train.py ...      (data-parallel; docs/TRAINING.md)
    train.py --resume RUN_DIR                            (continue a run as it was launched)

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
batch is a function of (seed, step) alone: the epoch's permutation is seeded by (seed, epoch)
(a distributed sampler with per-epoch seeds), the goals and augmentation by (seed, step). So a
resumed run continues exactly where it stopped, loader workers make the batches the training
process would, and N processes each take their rows of the one-process batch: --batch is the
global batch, each process computes --batch / N rows, DDP averages the gradients and BatchNorm
takes its statistics over the global batch (--no-sync-bn: per process), so N processes compute
what one computes (tests/test_train_distributed.py checks 1e-5 after 20 steps). Rank 0 alone
logs, evaluates and writes; the others wait for it.

Outputs in --out-dir:

    checkpoint_latest.pth   this project's checkpoint format (gnm_checkpoint.py), with the
                            optimizer state and what resuming needs (RNG states, AMP gradient
                            scaler, the partial log window); written atomically (temp file,
                            fsync, rename) each epoch, every --checkpoint-every steps, every
                            --checkpoint-min minutes, on Ctrl-C / SIGTERM and at the end.
                            --keep-epochs adds checkpoint_epochNNN.pth.
    run_args.json           the last launch's settings (for --resume RUN_DIR alone).
    log.jsonl               one JSON object a line: {"type": "train", ...} every --log-every
                            steps (loss terms, lr, step_s, samples_s), {"type": "eval", ...}
                            after each evaluation, "start" / "end" / "interrupted". On resume
                            the records past the checkpoint's step (work lost with a killed run)
                            are dropped, so every step is logged once. plot_run.py RUN_DIR draws
                            it to curves.png.
    NAME.pth                the final weights without optimizer state (~9 MB at the default
                            width): keep them beside the bundle for --init-from.
    NAME.yaml/.obs.onnx/.goal.onnx   the bundle (export_gnm.py), unless --no-export.
                            NAME is --export, default OUT_DIR/gnm.

Exit codes: 0 done, 1 export failed, 2 bad input (one line on stderr, before any training:
flags, --device cuda without CUDA, a --batch not divisible by the processes, a missing data
folder or split), 3 another process of a data-parallel run died or stopped answering for
--dist-timeout-s (one line; the last checkpoint is kept), 130 interrupted (a checkpoint was
written; rerun with --resume).
"""

import argparse
import contextlib
import datetime
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from gnm_tools import dataset as gnm_dataset
from gnm_tools import preprocess as gnm_preprocess
from gnm_tools import distributed
from gnm_tools import photometric
from gnm_tools.omp import set_omp_wait_policy

HERE = os.path.dirname(os.path.abspath(__file__))
LATEST = "checkpoint_latest.pth"
LOG = "log.jsonl"
RUN_ARGS = "run_args.json"       # the last launch's settings, for --resume RUN_DIR
TEST_KILL_ENV = "GNM_TRAIN_TEST_KILL"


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
    train.py --resume runs/gnm       (the run's own last settings; flags given override)
  on 4 GPUs of one machine, global batch 400, mixed precision (docs/TRAINING.md):
    gnm_torchrun.py --nproc_per_node 4 train.py --data DATA --out-dir runs/big \\
        --batch 400 --device cuda --amp --workers 4
  draw the curves of a run: plot_run.py runs/gnm
  paper ablations (same steps, same test split): --no-context, --unnormalised,
  one robot only: --datasets NAME"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        description="Train a GNM with the authors' sampling and loss on a CPU, a GPU or "
                    "many processes (torchrun), checkpoint, evaluate on the test split, and "
                    "export a model bundle.",
        formatter_class=_HelpFormatter, epilog=EPILOG)
    g = p.add_argument_group("data")
    g.add_argument("--data", action="append", default=None, metavar="DATA",
                   help="folder with data_config.yaml (or the yaml itself); repeatable; "
                        "required unless --resume RUN_DIR continues a run as it was launched")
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
                   help="photometric augmentation (see --light-augment) and small random "
                        "crops (the same for all frames of a sample)")
    g.add_argument("--light-augment", choices=("independent", "shared"), default="independent",
                   help="with --augment: independent (default) draws the light of the context "
                        "and of the goal apart, each over +-LIGHT_STOPS of exposure with "
                        "white balance, contrast, blur and sensor noise, and a little more per "
                        "context frame (a map recorded in other light; "
                        "gnm_tools/photometric.py); shared: the original colour jitter, one "
                        "draw for the whole sample (how gnm_sim v1 and v2 were trained)")
    g.add_argument("--light-stops", type=float, default=photometric.DEFAULT_STOPS,
                   help="exposure range of --light-augment independent, stops either way "
                        "(default %(default)s)")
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
    g.add_argument("--out-dir", default=None,
                   help="checkpoints, log and bundle go here (required unless --resume RUN_DIR)")
    g.add_argument("--resume", nargs="?", const=True, default=False, metavar="RUN_DIR",
                   help="continue from OUT_DIR/checkpoint_latest.pth (weights, optimizer, LR "
                        "schedule, step, sampler position, RNG states, log window). With "
                        "RUN_DIR and no --data: the run's last launch settings "
                        "(RUN_DIR/run_args.json), any flag given here overriding them")
    g.add_argument("--seed", type=int, default=0, help="seed of init, sampling, augmentation")
    g.add_argument("--threads", type=int, default=None,
                   help="torch CPU threads (default 2; under torchrun the CPU cores divided "
                        "by the processes on this machine, at least 1)")
    g.add_argument("--omp-wait", choices=("passive", "active", "default"), default="passive",
                   help="OpenMP idle-thread policy (OMP_WAIT_POLICY); passive is much faster "
                        "on cores shared with other jobs (an OMP_WAIT_POLICY in the "
                        "environment wins)")
    g.add_argument("--no-channels-last", action="store_true",
                   help="use NCHW memory format (slower on CPU; for comparison)")
    g.add_argument("--log-every", type=int, default=50, help="steps between train log lines")
    g.add_argument("--checkpoint-min", type=float, default=10.0,
                   help="also checkpoint every this many minutes")
    g.add_argument("--checkpoint-every", type=int, default=0, metavar="N",
                   help="also checkpoint every N steps (0: off)")
    g.add_argument("--progress", choices=("auto", "bar", "none"), default="auto",
                   help="progress bar with samples/s and ETA on stderr (python3-tqdm); auto: "
                        "when stderr is a terminal")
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
    g = p.add_argument_group(
        "devices and processes",
        "Data-parallel training: launch with torchrun (on Debian 12: scripts/gnm_torchrun.py) "
        "--nproc_per_node N [--nnodes M --rdzv_backend c10d --rdzv_endpoint HOST:PORT] "
        "train.py ...; --batch stays the global "
        "batch (each process takes --batch / N), rank 0 alone logs, evaluates and writes "
        "checkpoints, and the run computes what one process with the same --batch and --seed "
        "computes.")
    g.add_argument("--device", default="auto",
                   help="auto (cuda:LOCAL_RANK when CUDA is available, else cpu), cpu, cuda or "
                        "cuda:N")
    g.add_argument("--amp", action="store_true",
                   help="mixed precision on CUDA (float16 autocast + gradient scaling)")
    g.add_argument("--workers", type=int, default=0,
                   help="DataLoader worker processes making batches (0: in the training "
                        "process); the batches are the same either way")
    g.add_argument("--no-sync-bn", action="store_true",
                   help="data-parallel runs: BatchNorm statistics per process instead of over "
                        "the global batch (faster on CPU, no longer equal to one process)")
    g.add_argument("--dist-timeout-s", type=float, default=300.0,
                   help="a peer silent this long in a training step ends the run (exit 3); "
                        "waits for rank 0's evaluation, checkpoints and frame decoding allow "
                        "--dist-slow-timeout-min")
    g.add_argument("--dist-slow-timeout-min", type=float, default=120.0,
                   help="longest wait for rank 0's data loading, evaluation or checkpoint")
    g.add_argument("--float64", action="store_true",
                   help="train in float64 (slow): for numerical checks, e.g. that N processes "
                        "compute what one does, where float32 rounding would be amplified")
    g.add_argument("--bench", choices=("loader", "step"), default=None,
                   help="measure instead of training: samples/s of the data loader alone or of "
                        "training steps alone on one fixed batch, for --steps steps (default "
                        "20) after 2 untimed; prints one JSON line; writes nothing")
    return p


def check_args(args) -> None:
    if args.resume and args.init_from:
        raise InputError("--resume and --init-from exclude each other")
    if not args.data:
        raise InputError("--data is required (or --resume RUN_DIR to continue a run)")
    if not args.out_dir:
        raise InputError("--out-dir is required (or --resume RUN_DIR)")
    args.threads_defaulted = args.threads is None    # run_args.json keeps it unset
    if args.threads is None:
        args.threads = default_threads()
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
    if not (0.0 <= args.light_stops <= 4.0):
        raise InputError("--light-stops must be in [0, 4] stops")
    if args.workers < 0 or args.checkpoint_every < 0:
        raise InputError("--workers and --checkpoint-every must be >= 0")
    if not (args.dist_timeout_s > 0 and args.dist_slow_timeout_min > 0):
        raise InputError("--dist-timeout-s and --dist-slow-timeout-min must be > 0")
    world = distributed.env_world()[0]
    if args.batch % world:
        raise InputError(f"--batch {args.batch} is not divisible by the {world} processes "
                         f"(WORLD_SIZE): the global batch is split evenly, use a multiple of "
                         f"{world}")
    if args.bench and args.steps is None:
        args.steps = 20
    if args.epochs is None and args.steps is None and args.time_budget_min is None:
        args.epochs = 30
    if args.no_context:
        args.context_size = 0


# ----------------------------------------------------------------------------------------------
# model, checkpoints

def build_model(args, torch, gnm_model):
    """(model, init record); architecture from --init-from's checkpoint or from the flags."""
    if args.init_from:
        from gnm_tools import checkpoint as gnm_checkpoint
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

    In two halves so that loader workers ship uint8 frames, not 4x larger floats:
    ``prepare`` (in the loader: the training process or a worker) gathers the frames as uint8
    NHWC ([B, H, W, 3F], frames on the channel axis, so that the channels_last tensors the
    network wants are views, not copies) and draws every random number; ``finish`` (in the
    training process, on its device) relights (or colour-jitters), normalises, crops and flips.
    ``maker(batch, rng, shard)`` does both on the CPU.
    """

    def __init__(self, frames: np.ndarray, args, torch) -> None:
        self.frames = frames
        self.torch = torch
        self.augment = args.augment
        # independent: the context's and the goal's light drawn apart (photometric.py);
        # shared: one colour jitter for the whole sample; None: no photometric augmentation.
        self.light = args.light_augment if args.augment else None
        self.light_stops = args.light_stops
        self.flip = args.flip
        self.turn_weight = args.turn_weight
        self.channels_last = not args.no_channels_last

    def __call__(self, batch: gnm_dataset.Batch, rng: np.random.Generator,
                 shard: Optional[Tuple[int, int]] = None):
        return self.finish(self.prepare(batch, rng, shard))

    def prepare(self, batch: gnm_dataset.Batch, rng: np.random.Generator,
                shard: Optional[Tuple[int, int]] = None) -> Tuple:
        """uint8 frames, labels and augmentation parameters of rows shard = (lo, hi) of the
        batch (all rows by default), as CPU tensors.

        The random augmentation parameters are drawn for the whole batch, in the same order
        whatever the shard, and then sliced: each process of a data-parallel run makes exactly
        its rows of the batch one process would make.
        """
        torch = self.torch
        b = len(batch.frame_index)
        lo, hi = shard if shard is not None else (0, b)
        jitter = self._draw_jitter(rng, b) if self.light == "shared" else None
        light = None
        if self.light == "independent":
            context_frames = batch.frame_index.shape[1] - 1
            light = (photometric.draw(rng, b, context_frames, self.light_stops, per_frame=True),
                     photometric.draw(rng, b, 1, self.light_stops, per_frame=False))
        crop = self._draw_crop(rng, b) if self.augment else None
        flip = (rng.random(b) < 0.5) if self.flip else None
        rows = slice(lo, hi)
        frames = self.frames[batch.frame_index[rows]]                 # [b, F, H, W, 3] uint8
        obs_u8, goal_u8 = (self._nhwc(frames[:, :-1]), self._nhwc(frames[:, -1:]))
        actions = batch.actions[rows].copy()
        empty = torch.zeros(0)
        scale = bias = empty
        if jitter is not None:
            scale, bias = self._jitter_tensors(*(v[rows] for v in jitter))
        obs_light = obs_seed = goal_light = goal_seed = empty
        if light is not None:
            (op, o_seed), (gp, g_seed) = light
            obs_light, goal_light = (torch.from_numpy(np.ascontiguousarray(v[rows]))
                                     for v in (op, gp))
            # the noise is drawn for the whole batch and sliced (photometric.apply)
            obs_seed, goal_seed = (torch.tensor([sd, b, lo], dtype=torch.int64)
                                   for sd in (o_seed, g_seed))
        crop_rows, theta = torch.zeros(0, dtype=torch.int64), empty
        if crop is not None:
            idx, c_scale, tx, ty = crop
            keep = (idx >= lo) & (idx < hi)
            crop_rows = torch.from_numpy(idx[keep] - lo)
            theta = torch.from_numpy(self._theta(c_scale[keep], tx[keep], ty[keep]))
        flip_rows = torch.zeros(0, dtype=torch.int64)
        if flip is not None:
            flip = flip[rows]
            if flip.any():
                flip_rows = torch.from_numpy(np.flatnonzero(flip))
                actions[flip, :, 1] *= -1
                actions[flip, :, 3] *= -1
        weight = np.where(batch.turning[rows], self.turn_weight, 1.0).astype(np.float32)
        return (obs_u8, goal_u8, torch.from_numpy(batch.distance[rows]),
                torch.from_numpy(actions), torch.from_numpy(batch.action_mask[rows] * weight),
                scale, bias, crop_rows, theta, flip_rows, obs_light, obs_seed, goal_light,
                goal_seed)

    def finish(self, prepared: Tuple, device=None, dtype=None) -> Tuple:
        """(obs, goal, distance, actions, weight) tensors on ``device`` (default: where the
        frames are) from ``prepare``'s output; images in ``dtype`` (default float32)."""
        import eval_offline
        torch = self.torch
        if device is not None and torch.device(device).type != "cpu":
            prepared = tuple(t.to(device, non_blocking=True) for t in prepared)
        (obs_u8, goal_u8, dist, actions, weight, scale, bias, crop_rows, theta, flip_rows,
         obs_light, obs_seed, goal_light, goal_seed) = prepared
        dtype = dtype or torch.float32
        dev = obs_u8.device
        obs, goal = (torch.empty(u8.shape, dtype=torch.float32, device=dev).copy_(u8)
                     for u8 in (obs_u8, goal_u8))
        jitter = (scale, bias) if scale.numel() else None
        relit = obs_light.numel() > 0
        for x, light, seeds in ((obs, obs_light, obs_seed), (goal, goal_light, goal_seed)):
            f = x.shape[-1] // 3
            if relit:
                photometric.apply(x, light, seeds, torch)   # on raw 0..255, then normalised
                sc, bi = (v.to(dev) for v in eval_offline.normalisation_affine(f))
            elif jitter is None:
                sc, bi = (v.to(dev) for v in eval_offline.normalisation_affine(f))
            else:
                sc, bi = (v.repeat(1, 1, 1, f) for v in jitter)
            torch.addcmul(bi, x, sc, out=x)
            if jitter is not None:
                lo_v, hi_v = (v.to(dev) for v in self._bounds(f))
                torch.maximum(x, lo_v, out=x)
                torch.minimum(x, hi_v, out=x)
        if len(crop_rows):
            self._random_crop(crop_rows, theta, obs, goal)
        if len(flip_rows):
            for x in (obs, goal):
                x[flip_rows] = x[flip_rows].flip(2)
        if dtype != torch.float32:
            obs, goal, dist, actions, weight = (t.to(dtype) for t in (obs, goal, dist, actions,
                                                                      weight))
        return (eval_offline.nhwc_to_network(obs, self.channels_last),
                eval_offline.nhwc_to_network(goal, self.channels_last), dist, actions, weight)

    def _nhwc(self, frames: np.ndarray):
        """uint8 [b, F, H, W, 3] -> uint8 tensor [b, H, W, 3F] (RGB of the oldest first)."""
        b, f, h, w, _ = frames.shape
        return self.torch.from_numpy(
            np.ascontiguousarray(frames.transpose(0, 2, 3, 1, 4)).reshape(b, h, w, 3 * f))

    def _bounds(self, frames: int):
        """Normalised values of pixel 0 and 255 per channel: jittered colours saturate there."""
        mean = np.tile(gnm_preprocess.IMAGENET_MEAN, frames)
        std = np.tile(gnm_preprocess.IMAGENET_STD, frames)
        return (self.torch.from_numpy((-mean / std).astype(np.float32)),
                self.torch.from_numpy(((1 - mean) / std).astype(np.float32)))

    @staticmethod
    def _draw_jitter(rng, b: int):
        """Per-sample brightness x0.8..1.2, contrast x0.8..1.2 about mid-grey and a colour cast
        (per-channel gain x0.9..1.1), the same for every frame of the sample."""
        bright = rng.uniform(0.8, 1.2, (b, 1))
        contrast = rng.uniform(0.8, 1.2, (b, 1))
        gain = rng.uniform(0.9, 1.1, (b, 3))
        return bright, contrast, gain

    def _jitter_tensors(self, bright, contrast, gain):
        """(scale, bias) [b, 1, 1, 3] folding the colour jitter into the ImageNet normalisation.

        Diagonal in colour so that it costs one multiply-add over the batch, like the plain
        normalisation: on x = v / 255 it is x' = g * (b * c * x + (1 - c) / 2), then clamped
        to [0, 1] (as a camera saturates).
        """
        torch = self.torch
        b = len(bright)
        mul = gain * bright * contrast / 255.0                          # on raw v
        add = gain * (1 - contrast) * 0.5
        mean = np.asarray(gnm_preprocess.IMAGENET_MEAN)
        std = np.asarray(gnm_preprocess.IMAGENET_STD)
        s = torch.from_numpy((mul / std).astype(np.float32)).view(b, 1, 1, 3)
        o = torch.from_numpy(((add - mean) / std).astype(np.float32)).view(b, 1, 1, 3)
        return s, o

    @staticmethod
    def _draw_crop(rng, b: int):
        """Half the samples get a crop of 85..100% of the image at a random place:
        (rows, scale, x shift, y shift)."""
        crop = np.flatnonzero(rng.random(b) < 0.5)
        n = len(crop)
        if not n:
            return crop, np.zeros(0), np.zeros(0), np.zeros(0)
        scale = rng.uniform(0.85, 1.0, n)
        tx = rng.uniform(-1, 1, n) * (1 - scale)
        ty = rng.uniform(-1, 1, n) * (1 - scale)
        return crop, scale, tx, ty

    @staticmethod
    def _theta(scale, tx, ty) -> np.ndarray:
        theta = np.zeros((len(scale), 2, 3), np.float32)
        theta[:, 0, 0] = scale
        theta[:, 1, 1] = scale
        theta[:, 0, 2] = tx
        theta[:, 1, 2] = ty
        return theta

    def _random_crop(self, crop_rows, theta, obs, goal) -> None:
        """In place: crop the given rows and resize back (bilinear), identical for all frames
        of a sample."""
        import torch.nn.functional as F
        b, h, w = obs.shape[:3]
        n = len(crop_rows)
        for x in (obs, goal):
            c = x.shape[3]
            grid = F.affine_grid(theta, [n, c, h, w], align_corners=False)
            out = F.grid_sample(x[crop_rows].permute(0, 3, 1, 2), grid, mode="bilinear",
                                padding_mode="border", align_corners=False)
            x[crop_rows] = out.permute(0, 2, 3, 1)


def gnm_loss(model, obs, goal, dist, actions, weight, alpha: float, F,
             total_weight: Optional[float] = None, world: int = 1):
    """(total, dist MSE, action MSE): the authors' loss; action term weighted by mask * weight.

    In a data-parallel run each process passes its rows, the weight summed over the global
    batch (total_weight) and the world size: DDP averages the processes' gradients, so the
    action term is scaled to make that average the one-process gradient of the global batch
    (the distance MSE already is: equal rows per process).
    """
    dist_pred, act_pred = model(obs, goal)
    dist_loss = F.mse_loss(dist_pred[:, 0].to(dist.dtype), dist)      # float32 under AMP
    per_sample = ((act_pred.to(actions.dtype) - actions) ** 2).mean(dim=(1, 2))
    if total_weight is None:
        total_w = weight.sum()
        action_loss = (per_sample * weight).sum() / total_w.clamp(min=1e-6)
    else:
        action_loss = (per_sample * weight).sum() * (world / max(total_weight, 1e-6))
    loss = alpha * 0.01 * dist_loss + (1.0 - alpha) * action_loss
    return loss, dist_loss, action_loss


# ----------------------------------------------------------------------------------------------
# main loop

class Logger:
    """JSONL metrics log; only rank 0 of a data-parallel run writes one."""

    def __init__(self, path: str, enabled: bool = True) -> None:
        self.f = open(path, "a", encoding="utf-8") if enabled else None

    def write(self, record: Dict[str, Any]) -> None:
        if self.f is None:
            return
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


def default_threads() -> int:
    """2 in one process; under torchrun the cores shared by the processes of this machine."""
    try:
        local = int(os.environ.get("LOCAL_WORLD_SIZE", "1") or 1)
    except ValueError:
        local = 1
    return 2 if local <= 1 else max(1, (os.cpu_count() or 2) // local)


def explicit_options(argv: Sequence[str]) -> set:
    """Destinations of the options given on the command line (not defaulted)."""
    p = build_parser()
    for action in p._actions:
        action.default = argparse.SUPPRESS
    ns, _ = p.parse_known_args(list(argv))
    return set(vars(ns))


def restore_run_args(args, argv: Sequence[str]) -> None:
    """--resume RUN_DIR: OUT_DIR is RUN_DIR; without --data, the run's saved launch settings
    (RUN_DIR/run_args.json) with the flags given now on top."""
    run_dir = args.resume
    if args.out_dir and os.path.abspath(args.out_dir) != os.path.abspath(run_dir):
        raise InputError(f"--resume {run_dir} and --out-dir {args.out_dir} name two runs")
    args.out_dir = run_dir
    args.resume = True
    if args.data is not None:
        return                       # the whole command given again, as before RUN_DIR existed
    path = os.path.join(run_dir, RUN_ARGS)
    try:
        with open(path, "r", encoding="utf-8") as f:
            saved = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: cannot be read ({e.__class__.__name__}); resume with the "
                         "run's own flags (--data ... --resume)") from None
    given = explicit_options(argv)
    for key, value in saved.items():
        if key in given or key in ("resume", "out_dir", "init_from", "bench") or \
                not hasattr(args, key):
            continue
        setattr(args, key, tuple(value) if key == "image_size" and value else value)


def resolve_device(spec: str, torch, local_rank: int):
    """torch.device for --device; cuda without a CUDA device is bad input."""
    spec = spec.strip().lower()
    if spec == "auto":
        spec = "cuda" if torch.cuda.is_available() else "cpu"
    if spec == "cpu":
        return torch.device("cpu")
    if spec == "cuda" or spec.startswith("cuda:"):
        if not torch.cuda.is_available():
            why = ("has no CUDA support" if not torch.backends.cuda.is_built()
                   else "finds no GPU")
            raise InputError(f"--device {spec}: CUDA is not available here (this PyTorch "
                             f"{why}); use --device cpu")
        if spec == "cuda":
            index = local_rank
        else:
            try:
                index = int(spec[5:])
            except ValueError:
                raise InputError(f"--device {spec}: expected cuda:N") from None
        if not 0 <= index < torch.cuda.device_count():
            raise InputError(f"--device {spec}: there are {torch.cuda.device_count()} CUDA "
                             "devices")
        return torch.device("cuda", index)
    raise InputError(f"--device {spec}: expected auto, cpu, cuda or cuda:N")


class _Exit(Exception):
    """Leave with this code; the message (if any) was printed by the rank that had it."""

    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


def on_rank0(dist_, fn):
    """fn() on rank 0, its result on every rank; its bad-input error on every rank (printed
    once, by rank 0)."""
    out = None
    if dist_.main:
        try:
            out = ("ok", fn())
        except (InputError, gnm_dataset.DataError) as e:
            out = ("error", str(e))
    out = dist_.broadcast(out)
    if out[0] == "error":
        if dist_.main:
            raise InputError(out[1])
        raise _Exit(2)
    return out[1]


def staged(dist_, fn):
    """fn() on every rank, local rank 0 first (it writes the frame cache the others read)."""
    result, err = None, None
    for phase in (0, 1):
        if (dist_.local_rank == 0) == (phase == 0):
            try:
                result = fn()
            except (InputError, gnm_dataset.DataError) as e:
                err = str(e)
        if dist_.agree_slow([err is not None])[0]:
            if err is not None and dist_.main:
                raise InputError(err)
            if err is not None and dist_.local_rank == 0:
                print(f"train: error: rank {dist_.rank}: {err}", file=sys.stderr)
            raise _Exit(2)
    return result


def truncate_log(path: str, step: int) -> int:
    """Drop the train / eval records past ``step`` (work lost with a killed run, redone after
    --resume) and any line cut short by the kill: the log then has each step once."""
    if not os.path.isfile(path):
        return 0
    keep, dropped = [], 0
    with open(path, "r", encoding="utf-8") as f:
        for line in f:
            try:
                rec = json.loads(line)
            except ValueError:
                dropped += 1
                continue
            if rec.get("type") in ("train", "eval") and int(rec.get("step", 0)) > step:
                dropped += 1
                continue
            keep.append(line if line.endswith("\n") else line + "\n")
    if dropped:
        tmp = f"{path}.tmp{os.getpid()}"
        with open(tmp, "w", encoding="utf-8") as f:
            f.writelines(keep)
        os.replace(tmp, path)
    return dropped


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    rank = 0
    try:
        rank = distributed.env_world()[1]
        if isinstance(args.resume, str):
            restore_run_args(args, argv)
        set_omp_wait_policy(args.omp_wait)
        command = " ".join(shlex.quote(a) for a in [sys.argv[0]] + argv)
        check_args(args)
        return run(args, command)
    except (InputError, gnm_dataset.DataError, distributed.LaunchError) as e:
        if rank == 0:
            print(f"train: error: {e}", file=sys.stderr)
        return 2
    except _Exit as e:
        return e.code
    except distributed.PeerLost as e:
        distributed.hard_exit(3, f"train: error: rank {rank}: lost the other processes "
                                 f"before training ({e})")


def run(args, command: str) -> int:
    wall_start = time.time()
    dist_ = distributed.Dist()
    world, rank = dist_.world, dist_.rank
    import torch
    import torch.nn.functional as F
    import eval_offline
    from gnm_tools import checkpoint as gnm_checkpoint
    from gnm_tools import model as gnm_model
    from gnm_tools import loader as step_loader
    from gnm_tools.progress import Progress

    device = resolve_device(args.device, torch, dist_.local_rank)
    if args.amp and device.type != "cuda":
        raise InputError("--amp needs a CUDA device (--device cuda); on CPU train in float32")
    if args.amp and args.float64:
        raise InputError("--amp and --float64 exclude each other")
    torch.set_num_threads(args.threads)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:
        pass
    # every check of the data that needs no decoding, before any process group is formed
    specs = gnm_dataset.load_specs(args.data, args.datasets)
    if args.on_bad_data == "stop":
        gnm_dataset.check_folders(specs, [args.train_split] +
                                  ([] if args.no_eval or args.bench else [args.test_split]))
    if dist_.main and not args.bench:
        os.makedirs(args.out_dir, exist_ok=True)
    dist_.init(device.type, args.dist_timeout_s, args.dist_slow_timeout_min * 60.0)
    if device.type == "cuda":
        torch.cuda.set_device(device)
    if dist_.main and not args.bench:
        record = {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(args).items()
                  if k not in ("resume", "bench", "threads_defaulted")}
        if args.threads_defaulted:      # chosen from this launch's process count
            record["threads"] = None
        tmp = os.path.join(args.out_dir, RUN_ARGS + ".tmp")
        with open(tmp, "w", encoding="utf-8") as f:
            json.dump(record, f, indent=1, default=str)
        os.replace(tmp, os.path.join(args.out_dir, RUN_ARGS))
    resume = on_rank0(dist_, lambda: read_latest(args.out_dir, torch)) if args.resume else None

    if resume:
        model = gnm_model.GNM(**resume["config"])
        if args.float64:
            model = model.double()
        model.load_state_dict(resume["model_state"])
        args.context_size = model.context_size
        args.len_traj_pred = model.len_traj_pred
        args.image_size = tuple(resume["data"]["image_size"])
        args.unnormalised = not resume["data"].get("waypoints_normalised", True)
        init_record = {k: v for k, v in resume["training"].items()
                       if k in ("init_from", "init_format")}
    else:
        model, init_record = build_model(args, torch, gnm_model)
        if args.float64:
            model = model.double()
    image_size = tuple(args.image_size or (85, 64))
    preprocess = gnm_preprocess.CROP_4_3_BICUBIC
    cache_dir = None if args.cache_dir == "none" else args.cache_dir
    normalised = not args.unnormalised

    def load_data():
        need = max(gnm_dataset.min_trajectory_length(args.context_size, args.len_traj_pred, s)
                   for s in specs)
        train_data = gnm_dataset.load_split(specs, args.train_split, image_size, preprocess,
                                            args.on_bad_data, min_length=need,
                                            cache_dir=cache_dir, threads=args.threads,
                                            quiet=not dist_.main, shared=world > 1)
        sampler = gnm_dataset.Sampler(train_data, args.context_size, args.len_traj_pred,
                                      normalised, args.negative_prob,
                                      turn_threshold_deg=args.turn_deg,
                                      cross_view_prob=args.cross_view_prob)
        evals = []
        if not args.no_eval and not args.bench and dist_.main:   # rank 0 alone evaluates
            need_eval = max(gnm_dataset.min_trajectory_length(
                max(args.context_size, gnm_dataset.EVAL_MIN_HISTORY), args.len_traj_pred, s)
                for s in specs)
            test_data = gnm_dataset.load_split(train_data.specs, args.test_split, image_size,
                                               preprocess, args.on_bad_data,
                                               min_length=need_eval, cache_dir=cache_dir,
                                               threads=args.threads)
            ts = gnm_dataset.Sampler(test_data, args.context_size, args.len_traj_pred,
                                     normalised, min_history=gnm_dataset.EVAL_MIN_HISTORY)
            evals.append(("test", test_data, ts, gnm_dataset.build_eval_set(ts, args.eval_obs)))
            if (ts.traj_view >= 0).any():     # distances across two camera mounts, apart
                evals.append(("test_cross_view", test_data, ts,
                              gnm_dataset.build_eval_set(ts, args.eval_obs, cross_view=True)))
        if args.eval_train_obs > 0 and not args.bench and dist_.main:
            tr = gnm_dataset.Sampler(train_data, args.context_size, args.len_traj_pred,
                                     normalised, min_history=gnm_dataset.EVAL_MIN_HISTORY)
            evals.append(("train", train_data, tr,
                          gnm_dataset.build_eval_set(tr, args.eval_train_obs, seed=4321)))
        return train_data, sampler, evals

    train_data, sampler, evals = staged(dist_, load_data)
    has_evals = bool(dist_.broadcast(bool(evals)))       # rank 0 evaluates, the others wait

    channels_last = not args.no_channels_last
    if channels_last:
        model = model.to(memory_format=torch.channels_last)
    net = model.to(device)
    net.train()
    optimizer = torch.optim.Adam(net.parameters(), lr=args.lr)
    scaler = torch.cuda.amp.GradScaler() if args.amp else None
    step, elapsed = 0, 0.0
    resume_state: Dict[str, Any] = {}
    if resume:
        optimizer.load_state_dict(resume["optimizer_state"])
        step = int(resume["training"].get("step", 0))
        elapsed = float(resume["training"].get("elapsed_s", 0.0))
        resume_state = resume.get("resume_state") or {}
        if resume_state.get("torch_rng") is not None:
            torch.set_rng_state(resume_state["torch_rng"])
        if device.type == "cuda" and resume_state.get("cuda_rng") is not None:
            torch.cuda.set_rng_state(resume_state["cuda_rng"], device)
        if scaler is not None and resume_state.get("grad_scaler"):
            scaler.load_state_dict(resume_state["grad_scaler"])
    sync_bn = world > 1 and not args.no_sync_bn
    ddp = dist_.wrap(net, device, sync_bn)
    local_batch = args.batch // world
    shard = (rank * local_batch, (rank + 1) * local_batch)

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

    maker = InputMaker(train_data.frames, args, torch)
    perm_cache: Dict[int, np.ndarray] = {}

    def make_step(s: int):
        """This process's rows of step s's batch: a function of (seed, s) alone."""
        epoch, pos = divmod(s, steps_per_epoch)
        perm = perm_cache.get(epoch)
        if perm is None:
            perm_cache.clear()
            epoch_rng = np.random.default_rng([args.seed, 7, epoch])
            perm = (epoch_rng.permutation(len(sampler)) if sample_p is None else
                    epoch_rng.choice(len(sampler), len(sampler), p=sample_p))
            perm_cache[epoch] = perm
        ids = perm[pos * args.batch:(pos + 1) * args.batch]
        rng = np.random.default_rng([args.seed, 11, s])
        return maker.prepare(sampler.make_batch(ids, rng), rng, shard)

    def train_step(batch) -> Tuple[Any, Any, Any]:
        obs, goal, dist_t, actions, weight = maker.finish(
            batch, device, torch.float64 if args.float64 else None)
        total_w = dist_.sum_floats([float(weight.sum())])[0] if world > 1 else None
        for group in optimizer.param_groups:
            group["lr"] = lr_now()
        with (torch.autocast(device_type="cuda", dtype=torch.float16) if args.amp
              else contextlib.nullcontext()):
            loss, dl, al = gnm_loss(ddp, obs, goal, dist_t, actions, weight, args.alpha, F,
                                    total_w, world)
        optimizer.zero_grad(set_to_none=True)
        if scaler is not None:
            scaler.scale(loss).backward()
            scaler.step(optimizer)
            scaler.update()
        else:
            loss.backward()
            optimizer.step()
        return loss, dl, al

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

    if args.bench:
        return bench(args, dist_, device, step_loader, make_step, train_step, step, max_steps,
                     net, gnm_model, torch)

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
    log_path = os.path.join(args.out_dir, LOG)
    dropped = truncate_log(log_path, step) if (resume and dist_.main) else 0
    logger = Logger(log_path, enabled=dist_.main)
    bar = Progress(args.progress, max_steps * args.batch if max_steps else None,
                   step * args.batch, enabled=dist_.main)
    say = bar.print if dist_.main else (lambda text: None)
    n_params = gnm_model.count_trainable_parameters(net)
    placement = (f"{world} processes x {local_batch} (global batch {args.batch}), "
                 f"{dist_.backend}, BatchNorm {'synchronised' if sync_bn else 'per process'}"
                 if world > 1 else f"batch {args.batch}")
    say(f"model: width {net.width}, last conv {net.last_channel}, encodings "
        f"{net.obs_encoding_size}/{net.goal_encoding_size}, context {net.context_size}, "
        f"{n_params:,} parameters; {len(sampler)} train observations, {steps_per_epoch} "
        f"steps/epoch at batch {args.batch}; "
        f"{'resuming at step ' + str(step) if resume else 'starting'}")
    shared = isinstance(train_data.frames, np.memmap)
    say(f"device {device}{' (AMP float16)' if args.amp else ''}, {placement}, "
        f"{args.threads} CPU threads, {args.workers} loader workers"
        f"{', frames shared by the processes (memory-mapped cache)' if shared else ''}")
    logger.write({"type": "start", "command": command, "step": step, "parameters": n_params,
                  "config": net.config(), "data": data_record, "resumed": bool(resume),
                  "world_size": world, "global_batch": args.batch, "device": str(device),
                  "amp": bool(args.amp), "sync_bn": sync_bn, "workers": args.workers,
                  "log_records_dropped": dropped})

    last_eval: Dict[str, Any] = dict(resume["training"].get("last_eval") or {}) if resume else {}
    state = {"loss": None, "dist_loss": None, "action_loss": None}
    window = resume_state.get("log_window") or {}
    sums = np.zeros(3)
    count = int(window.get("count", 0))
    if dist_.main and window.get("sums") is not None:
        sums = np.asarray(window["sums"], np.float64) * world

    def global_window() -> Dict[str, Any]:
        """The log window's loss sums over all ranks, as one process would hold them."""
        tot = dist_.sum_floats(list(sums))
        return {"sums": [v / world for v in tot], "count": count}

    def save(extra_name: Optional[str] = None, weights_only_path: Optional[str] = None,
             window_state: Optional[Dict[str, Any]] = None) -> str:
        training = {
            "epoch": step // steps_per_epoch, "step": step, "steps_per_epoch": steps_per_epoch,
            "elapsed_s": round(elapsed, 1), "elapsed_min": round(elapsed / 60.0, 2),
            "lr": lr_now(), "batch": args.batch, "seed": args.seed, "threads": args.threads,
            "alpha": args.alpha, "augment": args.augment,
            "light_augment": args.light_augment if args.augment else "none",
            "light_stops": args.light_stops, "flip": args.flip,
            "turn_weight": args.turn_weight, "negative_prob": args.negative_prob,
            "dataset_balance": args.dataset_balance,
            "lr_decay": args.lr_decay, "base_lr": args.lr, "channels_last": channels_last,
            "world_size": world, "device": device.type, "amp": bool(args.amp),
            "sync_bn": sync_bn,
            "command": command, "git_commit": git_commit(),
            "torch_version": str(torch.__version__), **init_record,
        }
        for key in ("loss", "dist_loss", "action_loss"):
            if state[key] is not None:
                training[f"train_{key}"] = round(float(state[key]), 5)
        if last_eval:
            training["last_eval"] = last_eval
        if weights_only_path:
            gnm_checkpoint.save_project_checkpoint(weights_only_path, net,
                                                   image_size=image_size, preprocess=preprocess,
                                                   data=data_record, training=training)
            return weights_only_path
        extra = {"torch_rng": torch.get_rng_state(),
                 "cuda_rng": torch.cuda.get_rng_state(device) if device.type == "cuda" else None,
                 "grad_scaler": scaler.state_dict() if scaler is not None else None,
                 "log_window": window_state,
                 "note": "batches are a function of (seed, step): no sampler state to keep"}
        path = os.path.join(args.out_dir, LATEST)
        gnm_checkpoint.save_project_checkpoint(path, net, image_size=image_size,
                                               preprocess=preprocess, data=data_record,
                                               training=training, optimizer=optimizer,
                                               resume_state=extra)
        if extra_name:
            gnm_checkpoint.save_project_checkpoint(
                os.path.join(args.out_dir, extra_name), net, image_size=image_size,
                preprocess=preprocess, data=data_record, training=training,
                optimizer=optimizer, resume_state=extra)
        return path

    ckpt_step = [step if resume else None]

    def checkpoint(extra_name: Optional[str] = None) -> str:
        """Every rank calls it at the same step; rank 0 writes, the others wait."""
        w = global_window()
        path = save(extra_name, window_state=w) if dist_.main else ""
        dist_.wait_slow()
        ckpt_step[0] = step
        return path

    def run_evals() -> None:
        nonlocal last_eval
        if dist_.main:
            for tag, data, smp, ev in evals:
                pred = eval_offline.TorchPredictor(net, channels_last)
                r = eval_offline.evaluate(pred, data, smp, ev)
                overall = r["scores"]["all"]
                say(f"[step {step}, {elapsed / 60:.1f} min] " + eval_line(tag, overall))
                logger.write({"type": "eval", "split": tag, "step": step,
                              "epoch": step // steps_per_epoch, "elapsed_min": elapsed / 60.0,
                              "eval_seconds": r["eval_seconds"], "scores": r["scores"]})
                last_eval[tag] = {k: (round(v, 4) if isinstance(v, float) else v)
                                  for k, v in overall.items()}
                last_eval[tag]["step"] = step
            net.train()
        dist_.wait_slow()

    kill_rank, kill_step, kill_signal = _test_kill_point()
    batches = None
    t_log = time.time()
    last_ckpt = elapsed
    last_eval_t = elapsed
    stop = distributed.StopSignals()
    try:
        with stop:
            batches = step_loader.step_batches(make_step, step, max_steps, args.workers,
                                               pin_memory=device.type == "cuda")
            while True:
                if max_steps is not None and step >= max_steps:
                    break
                interrupted, over_budget, session_over = dist_.agree([
                    stop.flag,
                    dist_.main and budget_s is not None and elapsed >= budget_s,
                    dist_.main and ((args.session_steps is not None and
                                     step - session_start_step >= args.session_steps) or
                                    (args.session_min is not None and
                                     time.time() - session_start >= args.session_min * 60))])
                if over_budget:
                    break
                if interrupted:
                    raise _AgreedStop
                if session_over:
                    path = checkpoint()
                    logger.write({"type": "session_end", "step": step,
                                  "elapsed_min": elapsed / 60.0})
                    say(f"session over at step {step}: wrote {path}; continue with the same "
                        "command plus --resume")
                    bar.close()
                    return 0
                t0 = time.time()
                loss, dl, al = train_step(next(batches))
                step += 1
                elapsed += time.time() - t0
                if rank == kill_rank and step == kill_step:
                    os.kill(os.getpid(), kill_signal)      # tests: a crash or a hang
                vals = (float(loss), float(dl), float(al))
                sums += vals
                count += 1
                state.update(loss=vals[0], dist_loss=vals[1], action_loss=vals[2])
                bar.update(args.batch, loss=f"{vals[0]:.4f}")
                if step % args.log_every == 0 or step == max_steps:
                    now = time.time()
                    w = global_window()
                    means = np.asarray(w["sums"]) / max(count, 1)
                    step_s = (now - t_log) / max(count, 1)
                    rec = {"type": "train", "step": step, "epoch": step // steps_per_epoch,
                           "loss": means[0], "dist_loss": means[1], "action_loss": means[2],
                           "lr": lr_now(), "step_s": step_s,
                           "samples_s": args.batch / step_s if step_s > 0 else None,
                           "elapsed_min": elapsed / 60.0}
                    say(f"step {step} epoch {rec['epoch']}: loss {means[0]:.4f} (dist "
                        f"{means[1]:.3f}, action {means[2]:.4f}), lr {rec['lr']:.2e}, "
                        f"{step_s:.3f} s/step, {args.batch / step_s:.1f} samples/s, "
                        f"{elapsed / 60:.1f} min")
                    logger.write(rec)
                    sums[:] = 0
                    count = 0
                    t_log = now
                end_of_epoch = step % steps_per_epoch == 0
                te = time.time()
                eval_due, ckpt_due = dist_.agree([
                    dist_.main and args.eval_min > 0 and elapsed - last_eval_t >=
                    args.eval_min * 60,
                    dist_.main and elapsed - last_ckpt >= args.checkpoint_min * 60])
                if end_of_epoch and args.eval_every > 0 and (step // steps_per_epoch) % \
                        args.eval_every == 0 and has_evals:
                    run_evals()
                    last_eval_t = elapsed
                elif eval_due and has_evals:
                    run_evals()
                    last_eval_t = elapsed
                if end_of_epoch:
                    checkpoint(f"checkpoint_epoch{step // steps_per_epoch:03d}.pth"
                               if args.keep_epochs else None)
                    last_ckpt = elapsed
                elif ckpt_due or (args.checkpoint_every and step % args.checkpoint_every == 0):
                    checkpoint()
                    last_ckpt = elapsed
                elapsed += time.time() - te
                t_log += time.time() - te
    except (_AgreedStop, KeyboardInterrupt) as e:
        # a stop every rank agreed on (collective checkpoint), or a second Ctrl-C: this rank
        # at once (one process: a checkpoint all the same)
        if isinstance(e, _AgreedStop):
            path = checkpoint()
        elif world == 1:
            path = save(window_state={"sums": list(sums), "count": count})
        else:
            path = (f"no checkpoint (the last is step {ckpt_step[0]}'s)"
                    if ckpt_step[0] is not None else "no checkpoint")
        bar.close()
        logger.write({"type": "interrupted", "step": step, "elapsed_min": elapsed / 60.0})
        if dist_.main:
            print(f"interrupted at step {step}: wrote {path}; continue with the same command "
                  "plus --resume", file=sys.stderr)
        return 130
    except (distributed.PeerLost, RuntimeError) as e:
        if isinstance(e, RuntimeError) and not isinstance(e, distributed.PeerLost) and \
                not (world > 1 and distributed.is_comm_error(e)):
            raise
        bar.close()
        # No checkpoint now: the other ranks' share of the log window is lost with them, so
        # the run continues exactly (log included) from the last checkpoint instead.
        kept = (f"the checkpoint of step {ckpt_step[0]} in {args.out_dir} is kept; continue "
                "with --resume" if ckpt_step[0] is not None else
                "no checkpoint was written yet; start again")
        distributed.hard_exit(3, f"train: error: rank {rank}: lost the other processes at "
                                 f"step {step} ({distributed.first_line(e)}); {kept}")
    finally:
        del batches

    if dist_.broadcast(has_evals and last_eval.get("test", {}).get("step") != step):
        run_evals()
    path = checkpoint()
    bar.close()
    if not dist_.main:
        dist_.close()
        return 0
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
    dist_.close()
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


class _AgreedStop(Exception):
    """Some rank got SIGINT / SIGTERM: every rank stops at this step boundary."""


def _test_kill_point() -> Tuple[int, int, int]:
    """GNM_TRAIN_TEST_KILL=RANK:STEP[:STOP|TERM] makes that rank SIGKILL (SIGSTOP, SIGTERM)
    itself after STEP: the crash, the hung peer and the preempted rank of the tests."""
    parts = os.environ.get(TEST_KILL_ENV, "").split(":")
    try:
        sig = {"STOP": signal.SIGSTOP, "TERM": signal.SIGTERM}.get(
            parts[2] if len(parts) > 2 else "", signal.SIGKILL)
        return int(parts[0]), int(parts[1]), sig
    except (ValueError, IndexError):
        return -1, -1, signal.SIGKILL


def bench(args, dist_, device, step_loader, make_step, train_step, step, max_steps, net,
          gnm_model, torch) -> int:
    """--bench loader|step: samples/s of the data loader alone, or of training steps alone on
    one fixed batch (all ranks train; the loader is timed per process)."""
    # untimed: 2 steps, plus the batches the workers prefetch (2 each) before the first is
    # asked for, so that the timed steps measure their steady rate
    warm, n = 2 + (2 * args.workers if args.bench == "loader" else 0), args.steps
    batches = step_loader.step_batches(make_step, step, None, args.workers,
                                       pin_memory=device.type == "cuda")
    load0 = os.getloadavg()[0]
    if args.bench == "loader":
        for _ in range(warm):
            next(batches)
        t0 = time.perf_counter()
        for _ in range(n):
            next(batches)
        dt = time.perf_counter() - t0
        rows = args.batch // dist_.world
    else:
        fixed = next(batches)
        del batches
        batches = None
        for _ in range(warm):
            train_step(fixed)
        if device.type == "cuda":
            torch.cuda.synchronize()
        t0 = time.perf_counter()
        for _ in range(n):
            loss, _, _ = train_step(fixed)
        float(loss)
        if device.type == "cuda":
            torch.cuda.synchronize()
        dt = time.perf_counter() - t0
        rows = args.batch
    del batches
    out = {"bench": args.bench, "steps": n, "step_s": dt / n,
           "samples_s": rows * n / dt, "batch": args.batch, "world_size": dist_.world,
           "rows_per_step": rows, "workers": args.workers, "device": str(device),
           "amp": bool(args.amp), "threads": args.threads,
           "parameters": gnm_model.count_trainable_parameters(net),
           "width": net.width, "image_size": list(args.image_size or (85, 64)),
           "load_before": round(load0, 2), "load_after": round(os.getloadavg()[0], 2)}
    if args.bench == "loader" or dist_.main:
        if args.bench == "loader" and dist_.world > 1:
            out["rank"] = dist_.rank
        print(json.dumps(out), flush=True)
    dist_.close()
    return 0


def dataset_sampling(sampler: gnm_dataset.Sampler, balance: str) -> Optional[np.ndarray]:
    """Per-observation sampling probabilities for --dataset-balance (None: a plain shuffle).

    Dataset d gets a share proportional to weight_d * n_d ** a of the draws (weight_d from its
    data_config entry, default 1), a = 1 / 0.5 / 0 for proportional / sqrt / equal; an epoch
    is then len(sampler) draws with replacement.
    """
    weights = np.array([s.weight for s in sampler.data.specs], np.float64)
    if balance == "proportional" and np.all(weights == 1.0):
        return None
    ds = sampler.traj_ds[sampler.sample_traj]
    counts = np.bincount(ds, minlength=len(weights)).astype(np.float64)
    power = {"proportional": 1.0, "sqrt": 0.5, "equal": 0.0}[balance]
    share = np.where(counts > 0, weights * counts ** power, 0.0)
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
