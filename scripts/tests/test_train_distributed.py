#!/usr/bin/python3
"""Data-parallel, crash-safe and resumable training (train.py under torchrun, gloo on CPU).

    test_train_distributed.py [--keep] [--workdir DIR]

On a tiny synthetic dataset (gnm_dataset.write_synthetic_dataset) and a tiny network (width
0.25, 42x32 input), all runs 20 steps at global batch 8 with --augment --flip, in float64 so
that rounding is not amplified (in float32 this network's 20 steps already differ by ~7e-3
between 1 and 2 threads of one process):

- reference: one process, uninterrupted;
- torchrun --nproc_per_node 2 (scripts/gnm_torchrun.py, i.e. torch.distributed.run): rank 1
  gets SIGTERM after step 6 and every rank stops at one step, rank 0 checkpointing, exit 130;
  `torchrun ... train.py --resume RUN_DIR` (nothing else) goes on until rank 1 SIGKILLs itself
  after step 12: rank 0 ends at once with exit 3 and one clear line, keeping the step-10
  checkpoint; a second --resume finishes the run on 2 processes: parameters equal the
  reference within 1e-5, the log has each step once and the same losses;
- one process SIGKILLed after step 8 (checkpoints every 5 steps), resumed with 2 DataLoader
  workers: bit-identical to the reference, log records equal, no gap or duplicate;
- a hung peer (rank 1 SIGSTOPs itself; two ranks started with torchrun's environment
  variables, float32, --dist-timeout-s 6): rank 0 times out and exits 3 with one line, no hang;
- bad input exits 2 with one line before training: --device cuda without CUDA, --amp on CPU,
  a batch not divisible by WORLD_SIZE, a data_config naming a missing folder;
- a data_config mixing datasets from elsewhere with weights (and the authors' train:/test:
  split keys and a known dataset name without metric_waypoint_spacing) samples as weighted;
- the processes of a run share one memory-mapped copy of the frames (load_split shared=True);
- checkpoints are atomic (a failing write leaves the previous file intact); the JSONL log has
  samples/s; the progress bar shows samples/s; plot_run.py draws the curves to PNG.

Exit 0 when all pass. About 90 s on 2 cores.
"""

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
sys.path.insert(0, SCRIPTS)
PY = sys.executable
TORCHRUN = [PY, os.path.join(SCRIPTS, "gnm_torchrun.py")]

FAILURES = []


def check(cond: bool, what: str) -> None:
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("WORLD_SIZE", "RANK", "LOCAL_RANK", "LOCAL_WORLD_SIZE", "MASTER_ADDR",
                        "MASTER_PORT", "GNM_TRAIN_TEST_KILL")}
    env.update(extra)
    return env


def run(cmd, expect=0, what="", env=None, timeout=300):
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=SCRIPTS,
                       env=env or clean_env(), timeout=timeout)
    ok = p.returncode == expect if expect is not None else p.returncode != 0
    check(ok, f"{what} exits {expect if expect is not None else 'non-zero'} "
              f"(got {p.returncode}, {time.time() - t0:.1f} s)")
    if not ok:
        print(p.stdout[-3000:], p.stderr[-3000:], sep="\n")
    return p


def train(*args):
    return [PY, "train.py", *args]


def torchrun(*args):
    return TORCHRUN + ["--nproc_per_node", "2", "--master_addr", "127.0.0.1", "--master_port",
                       str(free_port()), "train.py", *args]


def load(run_dir):
    import torch
    return torch.load(os.path.join(run_dir, "checkpoint_latest.pth"), map_location="cpu")


def max_diff(a, b) -> float:
    return max(float((a["model_state"][k].double() - b["model_state"][k].double()).abs().max())
               for k in a["model_state"] if a["model_state"][k].is_floating_point())


def train_log(run_dir):
    with open(os.path.join(run_dir, "log.jsonl")) as f:
        recs = [json.loads(line) for line in f]
    return recs, [r for r in recs if r["type"] == "train"]


def one_error_line(p, *words) -> bool:
    lines = [ln for ln in p.stderr.strip().splitlines() if ln.startswith("train: error")]
    return len(lines) == 1 and all(w in lines[0] for w in words)


def main() -> int:
    work = None
    if "--workdir" in sys.argv:
        work = sys.argv[sys.argv.index("--workdir") + 1]
        os.makedirs(work, exist_ok=True)
    tmp = work or tempfile.mkdtemp(prefix="gnm_train_dist_test.")
    t_start = time.time()
    try:
        from gnm_tools import dataset as gnm_dataset
        from gnm_tools import sampling
        data = os.path.join(tmp, "data")
        shutil.rmtree(data, ignore_errors=True)
        for d in ("ref", "ddp", "kill", "hung", "bad"):
            shutil.rmtree(os.path.join(tmp, d), ignore_errors=True)
        gnm_dataset.write_synthetic_dataset(data, datasets=2, trajectories=6, length=32,
                                            image_size=(80, 60), seed=1)
        common = ["--data", data, "--width", "0.25", "--last-channel", "64",
                  "--encoding-size", "64", "--image-size", "42x32", "--batch", "8",
                  "--steps", "20", "--log-every", "2", "--checkpoint-every", "5",
                  "--augment", "--flip", "--turn-weight", "2", "--lr-decay", "cosine",
                  "--float64", "--no-eval", "--no-export", "--progress", "none"]
        ref = os.path.join(tmp, "ref")
        run(train(*common, "--out-dir", ref), what="reference: 1 process, 20 steps")
        a = load(ref)
        _, ref_train = train_log(ref)
        check([r["step"] for r in ref_train] == list(range(2, 21, 2)) and
              all(r.get("samples_s", 0) > 0 and "lr" in r and "dist_loss" in r and
                  "action_loss" in r for r in ref_train),
              "log.jsonl: a train record every 2 steps with loss terms, lr and samples/s")

        # ---- 2 processes: a rank stopped by SIGTERM, then a peer killed, resumed with
        # --resume RUN_DIR alone each time
        ddp = os.path.join(tmp, "ddp")
        p = run(torchrun(*common, "--out-dir", ddp), expect=None,
                what="torchrun x2 with SIGTERM to rank 1 after step 6",
                env=clean_env(GNM_TRAIN_TEST_KILL="1:6:TERM"))
        stopped = load(ddp)["training"]["step"]
        check(stopped in (6, 7) and "interrupted at step" in p.stderr and
              "exitcode  : 130" in p.stderr,
              f"SIGTERM to one rank: every rank stops at step {stopped}, rank 0 checkpoints, "
              "exit 130")
        t0 = time.time()
        p = run(torchrun("--resume", ddp, "--dist-timeout-s", "60"), expect=None,
                what="torchrun x2 --resume, rank 1 SIGKILLed after step 12",
                env=clean_env(GNM_TRAIN_TEST_KILL="1:12"))
        check(time.time() - t0 < 60 and one_error_line(p, "rank 0", "lost the other processes",
                                                       "step 10", "--resume"),
              "rank 0 stops at once: one line naming the kept step-10 checkpoint")
        check("2 processes x 4 (global batch 8)" in p.stdout and
              "BatchNorm synchronised" in p.stdout and f"resuming at step {stopped}" in p.stdout,
              "per-process batch printed (2 x 4); resumed from the SIGTERM checkpoint")
        check("frames shared by the processes" in p.stdout,
              "the processes share one memory-mapped copy of the frames")
        p = run(torchrun("--resume", ddp), what="torchrun x2 train.py --resume RUN_DIR")
        check("resuming at step 10" in p.stdout, "resumed at step 10 with the saved settings")
        b = load(ddp)
        diff = max_diff(a, b)
        check(b["training"]["step"] == 20 and b["training"]["world_size"] == 2 and diff < 1e-5,
              f"2 processes (killed + resumed) == 1 process, same global batch: max parameter "
              f"difference {diff:.1e} (< 1e-5)")
        recs, tr = train_log(ddp)
        steps = [r["step"] for r in tr]
        check(steps == list(range(2, 21, 2)), f"log: each step once, no gap ({steps})")
        check(max(abs(x["loss"] - y["loss"]) for x, y in zip(tr, ref_train)) < 1e-6,
              "log: the global-batch losses equal the one-process log")
        check(os.path.isfile(os.path.join(ddp, "run_args.json")) and
              [r["type"] for r in recs].count("start") == 3 and
              [r["type"] for r in recs].count("interrupted") == 1,
              "run_args.json; three starts and one interruption logged")

        # ---- one process SIGKILLed, resumed (with loader workers) -------------------------
        kill = os.path.join(tmp, "kill")
        run(train(*common, "--out-dir", kill), expect=-signal.SIGKILL,
            what="1 process SIGKILLed after step 8", env=clean_env(GNM_TRAIN_TEST_KILL="0:8"))
        check(load(kill)["training"]["step"] == 5, "the last checkpoint is step 5's")
        p = run(train(*common, "--out-dir", kill, "--resume", "--workers", "2",
                      "--progress", "bar"), what="--resume with 2 loader workers")
        c = load(kill)
        same = all(a["model_state"][k].equal(c["model_state"][k]) for k in a["model_state"])
        check(c["training"]["step"] == 20 and same,
              "killed + resumed == uninterrupted, bit for bit (workers make the same batches)")
        recs, tr = train_log(kill)
        check([r["step"] for r in tr] == list(range(2, 21, 2)) and
              [r["loss"] for r in tr] == [r["loss"] for r in ref_train],
              "log: no gap, no duplicate, the same losses (the partial log window resumed)")
        check("sample/s" in p.stderr, "progress bar with samples/s on stderr")

        # ---- a hung peer: timeout, clear message, no hang --------------------------------
        hung = os.path.join(tmp, "hung")
        port = str(free_port())
        procs = []
        for r in (0, 1):
            env = clean_env(MASTER_ADDR="127.0.0.1", MASTER_PORT=port, WORLD_SIZE="2",
                            RANK=str(r), LOCAL_RANK=str(r), LOCAL_WORLD_SIZE="2",
                            **({"GNM_TRAIN_TEST_KILL": "1:3:STOP"} if r else {}))
            # float32 (a faster step), and a timeout that a healthy step on a loaded CI machine
            # stays well under
            procs.append(subprocess.Popen(
                train(*[a for a in common if a != "--float64"], "--out-dir", hung,
                      "--dist-timeout-s", "6"), cwd=SCRIPTS,
                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
        t0 = time.time()
        try:
            _, err = procs[0].communicate(timeout=120)
            rc0 = procs[0].returncode
        except subprocess.TimeoutExpired:
            procs[0].kill()
            _, err = procs[0].communicate()
            rc0 = None
        finally:
            procs[1].kill()
            procs[1].communicate()
        lines = [ln for ln in err.splitlines() if ln.startswith("train: error")]
        check(rc0 == 3 and len(lines) == 1 and "lost the other processes" in lines[0] and
              "Timed out" in lines[0],
              f"hung peer: rank 0 exits 3 after the 6 s timeout ({time.time() - t0:.1f} s): "
              f"{lines[0][:100] if lines else err[-300:]}")

        # ---- bad input: exit 2, one line, before training -------------------------------
        import torch
        bad = os.path.join(tmp, "bad")
        if not torch.cuda.is_available():
            p = run(train(*common, "--out-dir", bad, "--device", "cuda"), expect=2,
                    what="--device cuda without CUDA")
            check(one_error_line(p, "--device cuda", "CUDA is not available"),
                  "--device cuda: one line")
        p = run(train(*common, "--out-dir", bad, "--amp", "--device", "cpu"), expect=2,
                what="--amp on CPU")
        check(one_error_line(p, "--amp"), "--amp on CPU: one line")
        p = run(train(*common, "--out-dir", bad, "--batch", "9"), expect=2,
                what="--batch 9 with WORLD_SIZE 2",
                env=clean_env(WORLD_SIZE="2", RANK="0", LOCAL_RANK="0"))
        check(one_error_line(p, "--batch 9", "not divisible", "2 processes"),
              "batch not divisible by the world size: one line")
        p = run(torchrun(*common, "--out-dir", bad, "--batch", "9"), expect=None,
                what="torchrun x2 --batch 9")
        check(one_error_line(p, "--batch 9", "not divisible") and
              p.stderr.count("exitcode  : 2") == 2,
              "under torchrun: one line (rank 0), both ranks exit 2, torchrun reports them")
        missing = os.path.join(tmp, "missing_cfg")
        os.makedirs(missing, exist_ok=True)
        with open(os.path.join(missing, "data_config.yaml"), "w") as f:
            f.write("datasets:\n  gone:\n    metric_waypoint_spacing: 0.2\n"
                    "    data_folder: no/such/folder\n")
        p = run(train(*common[2:], "--data", missing, "--out-dir", bad), expect=2,
                what="a data_config naming a missing folder")
        check(one_error_line(p, "no/such/folder", "does not exist") and
              not os.path.exists(os.path.join(bad, "log.jsonl")),
              "missing data folder: one line, nothing trained or logged")

        # ---- a weighted mixture from another folder, authors' split keys ----------------
        import numpy as np
        from gnm_tools import training
        mix = os.path.join(tmp, "mix")
        os.makedirs(mix, exist_ok=True)
        with open(os.path.join(mix, "data_config.yaml"), "w") as f:
            f.write("datasets:\n"
                    "  recon:\n"                         # authors' name: spacing 0.25 known
                    "    data_folder: ../data/synth_robot0\n"
                    "    train: ../data/splits/synth_robot0/train/\n"
                    "    test: ../data/splits/synth_robot0/test/\n"
                    "    weight: 3\n"
                    "  sim:\n"
                    "    metric_waypoint_spacing: 0.2\n"
                    "    data_folder: ../data/synth_robot1\n"
                    "    split_folder: ../data/splits/synth_robot1\n")
        specs = gnm_dataset.load_specs([mix])
        check([(s.name, s.weight, s.metric_waypoint_spacing) for s in specs] ==
              [("recon", 3.0, 0.25), ("sim", 1.0, 0.2)],
              "mixture config: weights, the authors' spacing for 'recon'")
        split = gnm_dataset.load_split(specs, "train", (42, 32), cache_dir=None, quiet=True)
        smp = sampling.Sampler(split, 5, 5)
        prob = training.dataset_sampling(smp, "proportional")
        ds = smp.traj_ds[smp.sample_traj]
        n = np.bincount(ds)
        share = [float(prob[ds == i].sum()) for i in (0, 1)]
        want = 3 * n[0] / (3 * n[0] + n[1])
        check(abs(share[0] - want) < 1e-9, f"dataset shares follow weight x size "
                                           f"({share[0]:.3f} vs {want:.3f})")
        check(training.dataset_sampling(
            sampling.Sampler(gnm_dataset.load_split(gnm_dataset.load_specs([data]), "train",
                                                       (42, 32), cache_dir=None, quiet=True),
                                5, 5), "proportional") is None,
              "no weights: a plain shuffle, as before")

        plain = gnm_dataset.load_split(gnm_dataset.load_specs([data]), "train", (42, 32),
                                       quiet=True)
        mapped = gnm_dataset.load_split(gnm_dataset.load_specs([data]), "train", (42, 32),
                                        quiet=True, shared=True)
        check(isinstance(mapped.frames, np.memmap) and
              np.array_equal(plain.frames, mapped.frames),
              "shared=True: the same frames, memory-mapped from the cache")

        # ---- atomic checkpoint ---------------------------------------------------------
        from gnm_tools import checkpoint as gnm_checkpoint
        from gnm_tools import model as gnm_model
        path = os.path.join(tmp, "atomic.pth")
        net = gnm_model.GNM(width=0.25, last_channel=64, obs_encoding_size=64,
                            goal_encoding_size=64, goal_hidden_size=64)
        gnm_checkpoint.save_project_checkpoint(path, net, training={"step": 1})
        real_save = torch.save

        def torn_save(obj, f, *a, **k):
            f.write(b"partial")
            raise OSError("disk full")
        torch.save = torn_save
        try:
            gnm_checkpoint.save_project_checkpoint(path, net, training={"step": 2})
            raised = False
        except OSError:
            raised = True
        finally:
            torch.save = real_save
        kept = torch.load(path, map_location="cpu")["training"]["step"]
        check(raised and kept == 1 and not [f for f in os.listdir(tmp) if ".tmp" in f],
              "a failed checkpoint write leaves the previous file and no temp file")

        # ---- plot ----------------------------------------------------------------------
        p = run([PY, "plot_run.py", ddp], what="plot_run.py RUN_DIR")
        png = os.path.join(ddp, "curves.png")
        with open(png, "rb") as f:
            check(f.read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(png) > 10000,
                  "curves.png written")
        run([PY, "plot_run.py", missing], expect=2, what="plot_run.py without a log")
    finally:
        if "--keep" not in sys.argv and work is None:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'FAILED: ' + str(len(FAILURES)) if FAILURES else 'all passed'} "
          f"({time.time() - t_start:.1f} s)")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
