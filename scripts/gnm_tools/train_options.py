"""train.py's command line: its flags, their checks, and the settings --resume RUN_DIR restores.

The flags: ``train.py --help`` (build_parser); the recipe, the outputs and the exit codes:
scripts/train.py's docstring. InputError is bad input of any kind (exit 2).
"""

import argparse
import json
import os
from typing import Sequence

from gnm_tools import dataset as gnm_dataset
from gnm_tools import distributed
from gnm_tools import photometric
from gnm_tools import preprocess as gnm_preprocess

RUN_ARGS = "run_args.json"       # the last launch's settings, for --resume RUN_DIR


class InputError(ValueError):
    """Bad command-line input or incompatible checkpoint: exit 2."""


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
    g.add_argument("--image-size", type=gnm_preprocess.parse_image_size, default=None,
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
                   help="start from these weights (any checkpoint gnm_tools/checkpoint.py "
                        "reads; its architecture wins over --width etc.); fresh optimizer and "
                        "schedule")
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
