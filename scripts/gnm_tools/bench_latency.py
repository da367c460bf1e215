"""Latency of a GNM in PyTorch eager and in OpenCV DNN, each engine in its own process.

main(argv) is bench_gnm.py's command; what it measures and why: its docstring.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

from gnm_tools import SCRIPTS


def timed(fn, repeats: int):
    """[median wall ms, min wall ms, median process-CPU ms] per call after two warm-ups.

    The CPU time (all threads together) hardly depends on other load; with --threads 1 it is
    the contention-free latency."""
    fn()
    fn()
    times, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        times.append((time.perf_counter() - t0) * 1000.0)
        cpu.append((time.process_time() - c0) * 1000.0)
    return [float(np.median(times)), float(np.min(times)), float(np.median(cpu))]


def peak_rss_mib() -> float:
    """This process's peak RSS (VmHWM; ru_maxrss would carry the parent's over exec)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def bench_torch(args, batches):
    import torch
    from gnm_tools import checkpoint as gnm_checkpoint
    from gnm_tools import preprocess as gnm_preprocess
    torch.set_num_threads(args.threads)
    model = gnm_checkpoint.load_checkpoint(args.checkpoint).model
    k = model.context_size
    w, h = args.image_size
    rng = np.random.default_rng(0)
    out = {"torch_version": str(torch.__version__)}
    for n in batches:
        obs = torch.from_numpy(gnm_preprocess.random_frames(rng, n, k + 1, h, w))
        goal = torch.from_numpy(gnm_preprocess.random_frames(rng, n, 1, h, w))
        goal_img = torch.cat([obs[:1].expand(n, -1, -1, -1), goal], dim=1).contiguous()

        def pairs():
            with torch.no_grad():
                model(obs, goal)

        def shared():
            with torch.no_grad():
                e = model.encode_observation(obs[:1])
                model.predict_from_encoding(e.expand(n, -1), goal_img)

        out[f"pairs_{n}"] = timed(pairs, args.repeats)
        out[f"shared_{n}"] = timed(shared, args.repeats)
    out["peak_rss_mib"] = peak_rss_mib()
    return out


def bench_opencv(args, batches):
    import cv2
    from gnm_tools import opencv_bundle
    from gnm_tools import preprocess as gnm_preprocess
    cvb, meta = opencv_bundle.OpenCVBundle.from_yaml(args.bundle, args.threads)
    k = int(meta["context_size"])
    w, h = meta["image_size"]
    rng = np.random.default_rng(0)
    out = {"opencv_version": str(cv2.__version__)}
    for n in batches:
        obs = gnm_preprocess.random_frames(rng, n, k + 1, h, w)
        goal = gnm_preprocess.random_frames(rng, n, 1, h, w)
        pair_img = np.concatenate([obs, goal], axis=1)
        shared_img = np.concatenate([np.repeat(obs[:1], n, axis=0), goal], axis=1)

        def pairs():
            cvb.predict(cvb.encode(obs), pair_img)

        def shared():
            cvb.predict(cvb.encode(obs[:1]), shared_img)

        out[f"pairs_{n}"] = timed(pairs, args.repeats)
        out[f"shared_{n}"] = timed(shared, args.repeats)
    n = max(batches)
    if n > 1:
        obs1 = gnm_preprocess.random_frames(rng, 1, k + 1, h, w)
        imgs = [np.concatenate([np.repeat(obs1, m, axis=0),
                                gnm_preprocess.random_frames(rng, m, 1, h, w)], axis=1)
                for m in (n, n - 1)]
        state = {"i": 0}

        def alternating():
            cvb.predict(cvb.encode(obs1), imgs[state["i"] % 2])
            state["i"] += 1

        out["alternating"] = [n, n - 1] + timed(alternating, args.repeats)
    out["peak_rss_mib"] = peak_rss_mib()
    return out


def prepare_random(tmp: str, threads: int):
    """A random width-1.0 GNM saved as the authors do (BatchNorm calibrated, so activations
    are realistic: default-init statistics make them vanish into float denormals, which
    slows CPUs down and would distort the timings), and its exported bundle."""
    from gnm_tools import export
    ckpt = os.path.join(tmp, "random_gnm.pth")
    proc = subprocess.run([sys.executable, os.path.join(SCRIPTS, "make_authors_checkpoint.py"),
                           "--out", ckpt, "--width", "1.0", "--cpu-tags"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        raise SystemExit(proc.returncode)
    name = os.path.join(tmp, "random_gnm")
    rc = export.main([ckpt, "--out", name, "--threads", str(threads)])
    if rc != 0:
        raise SystemExit(rc)
    return ckpt, name + ".yaml"


def child(engine: str, args, batches) -> dict:
    cmd = [sys.executable, os.path.join(SCRIPTS, "bench_gnm.py"), "--engine", engine,
           "--checkpoint", args.checkpoint, "--bundle", args.bundle,
           "--threads", str(args.threads), "--batch", args.batch, "--repeats", str(args.repeats)]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=SCRIPTS)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        raise SystemExit(proc.returncode)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="PyTorch vs OpenCV DNN latency of a GNM.")
    p.add_argument("--checkpoint", help="checkpoint (default: random width-1.0 network)")
    p.add_argument("--bundle", help="bundle yaml exported from that checkpoint")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--batch", default="1,20", help="comma-separated batch sizes")
    p.add_argument("--repeats", type=int, default=20)
    p.add_argument("--engine", choices=["torch", "opencv"], help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    batches = [int(b) for b in args.batch.split(",")]
    if args.engine:
        import yaml
        with open(args.bundle) as f:
            args.image_size = yaml.safe_load(f)["image_size"]
        result = (bench_torch if args.engine == "torch" else bench_opencv)(args, batches)
        print(json.dumps(result))
        return 0
    if bool(args.checkpoint) != bool(args.bundle):
        print("bench_gnm: error: give both --checkpoint and --bundle, or neither",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="bench_gnm.") as tmp:
        if not args.checkpoint:
            args.checkpoint, args.bundle = prepare_random(tmp, args.threads)
        t = child("torch", args, batches)
        c = child("opencv", args, batches)
    load = os.getloadavg()[0]
    print(f"{args.threads} threads; torch {t['torch_version']}, OpenCV {c['opencv_version']}; "
          f"load average {load:.2f} on {os.cpu_count()} CPUs; ms per call: "
          "wall median / wall min / CPU median")
    print(f"{'batch':>5}  {'torch pairs':>22}  {'torch shared':>22}  {'opencv pairs':>22}  "
          f"{'opencv shared':>22}")
    for n in batches:
        cells = [t[f"pairs_{n}"], t[f"shared_{n}"], c[f"pairs_{n}"], c[f"shared_{n}"]]
        print(f"{n:>5}  " + "  ".join(f"{m:6.1f} /{lo:6.1f} /{cp:6.1f}" for m, lo, cp in cells))
    if "alternating" in c:
        a = c["alternating"]
        print(f"opencv shared, N alternating {a[0]}/{a[1]}: {a[2]:.1f} / {a[3]:.1f} / "
              f"{a[4]:.1f} ms")
    print(f"peak RSS: torch process {t['peak_rss_mib']:.0f} MiB, OpenCV process "
          f"{c['peak_rss_mib']:.0f} MiB")
    return 0
