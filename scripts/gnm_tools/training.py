"""The training loop behind train.py: data, model, steps, checkpoints, resume, evaluation, export.

main(argv) is train.py's command (flags: train_options.py; the recipe, the outputs and the exit
codes: scripts/train.py's docstring). This module imports no torch at load time: main sets the
OpenMP wait policy first, which must happen before torch is imported.
"""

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
from gnm_tools import sampling
from gnm_tools import distributed
from gnm_tools import preprocess as gnm_preprocess
from gnm_tools.batches import InputMaker
from gnm_tools.omp import set_omp_wait_policy
from gnm_tools.train_options import RUN_ARGS, InputError, build_parser, check_args, \
    restore_run_args

HERE = os.path.dirname(os.path.abspath(__file__))
LATEST = "checkpoint_latest.pth"
LOG = "log.jsonl"
TEST_KILL_ENV = "GNM_TRAIN_TEST_KILL"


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
    from gnm_tools import evaluation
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
        sampler = sampling.Sampler(train_data, args.context_size, args.len_traj_pred,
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
            ts = sampling.Sampler(test_data, args.context_size, args.len_traj_pred,
                                     normalised, min_history=gnm_dataset.EVAL_MIN_HISTORY)
            evals.append(("test", test_data, ts, sampling.build_eval_set(ts, args.eval_obs)))
            if (ts.traj_view >= 0).any():     # distances across two camera mounts, apart
                evals.append(("test_cross_view", test_data, ts,
                              sampling.build_eval_set(ts, args.eval_obs, cross_view=True)))
        if args.eval_train_obs > 0 and not args.bench and dist_.main:
            tr = sampling.Sampler(train_data, args.context_size, args.len_traj_pred,
                                     normalised, min_history=gnm_dataset.EVAL_MIN_HISTORY)
            evals.append(("train", train_data, tr,
                          sampling.build_eval_set(tr, args.eval_train_obs, seed=4321)))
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
                pred = evaluation.TorchPredictor(net, channels_last)
                r = evaluation.evaluate(pred, data, smp, ev)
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


def dataset_sampling(sampler: sampling.Sampler, balance: str) -> Optional[np.ndarray]:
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
    from gnm_tools import export
    argv = [checkpoint, "--out", name, "--metric-waypoint-spacing", f"{spacing:.6g}",
            "--data-mixture", mixture, "--threads", str(threads)]
    print("export: export_gnm.py " + " ".join(shlex.quote(a) for a in argv), flush=True)
    return export.main(argv)
