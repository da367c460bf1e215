"""Time of a GNM training step per model size and memory format, and of the input path.

main(argv) is bench_train_step.py's command (docs/BENCHMARKS.md has its figures).
"""

import argparse
import json
import os
import time
from typing import Optional, Sequence

import numpy as np


def time_config(torch, gnm_model, width, last, enc, channels_last, batch, steps, warmup):
    import torch.nn.functional as F
    torch.manual_seed(0)
    model = gnm_model.GNM(width=width, last_channel=last, obs_encoding_size=enc,
                          goal_encoding_size=enc, goal_hidden_size=enc).train()
    fmt = torch.channels_last if channels_last else torch.contiguous_format
    model = model.to(memory_format=fmt)
    opt = torch.optim.Adam(model.parameters(), lr=5e-4)
    obs = torch.randn(batch, 18, 64, 85).contiguous(memory_format=fmt)
    goal = torch.randn(batch, 3, 64, 85).contiguous(memory_format=fmt)
    dist = torch.rand(batch) * 20
    act = torch.randn(batch, 5, 4)
    times, cpu = [], []
    for i in range(warmup + steps):
        t0 = time.perf_counter()
        c0 = time.process_time()
        d, a = model(obs, goal)
        loss = 0.005 * F.mse_loss(d[:, 0], dist) + 0.5 * F.mse_loss(a, act)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        if i >= warmup:
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
    return {"width": width, "last_channel": last, "encoding_size": enc,
            "channels_last": channels_last,
            "parameters": gnm_model.count_trainable_parameters(model),
            "step_s_median": float(np.median(times)), "step_s_min": float(np.min(times)),
            "cpu_s_median": float(np.median(cpu)),
            "steps_per_hour": int(3600 / float(np.median(times)))}


def time_input(torch, batch, steps):
    """Gather [B, 7] frames from a 20k-frame uint8 store, normalise, channels_last."""
    from gnm_tools import network_input
    frames = np.random.default_rng(0).integers(0, 256, (20000, 64, 85, 3), dtype=np.uint8)
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        idx = np.random.default_rng(1).integers(0, len(frames), (batch, 7))
        x = network_input.to_network_input(frames[idx])
        x[:, :18].contiguous(memory_format=torch.channels_last)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description="Time GNM training steps on CPU.")
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--steps", type=int, default=5, help="timed steps per config")
    p.add_argument("--warmup", type=int, default=2, help="untimed steps per config")
    p.add_argument("--configs", default="0.5/512/512,1.0/1280/1024",
                   help="comma-separated WIDTH/LAST_CHANNEL/ENCODING_SIZE")
    p.add_argument("--formats", default="channels_last,nchw",
                   help="memory formats to time: channels_last, nchw or both")
    p.add_argument("--omp-wait", choices=("passive", "active", "default"), default="default",
                   help="OMP_WAIT_POLICY to time under (default: the environment's)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    if args.omp_wait != "default":
        os.environ["OMP_WAIT_POLICY"] = args.omp_wait.upper()
    import torch
    from gnm_tools import model as gnm_model
    torch.set_num_threads(args.threads)
    results = []
    load0 = os.getloadavg()[0]
    print(f"torch {torch.__version__}, {args.threads} threads, batch {args.batch}, "
          f"OMP_WAIT_POLICY {os.environ.get('OMP_WAIT_POLICY', 'unset')}, "
          f"load average {load0:.2f} on {os.cpu_count()} CPUs", flush=True)
    for cfg in args.configs.split(","):
        w, last, enc = cfg.split("/")
        for fmt in args.formats.split(","):
            r = time_config(torch, gnm_model, float(w), int(last), int(enc),
                            fmt == "channels_last", args.batch, args.steps, args.warmup)
            results.append(r)
            print(f"width {r['width']}, last {r['last_channel']}, enc {r['encoding_size']}, "
                  f"{fmt:13s}: {r['step_s_median']:.3f} s/step (min {r['step_s_min']:.3f}), "
                  f"{r['parameters']:,} params, ~{r['steps_per_hour']} steps/h; process CPU "
                  f"{r['cpu_s_median']:.3f} s/step", flush=True)
    inp = time_input(torch, args.batch, 5)
    print(f"input path (gather 7 frames x {args.batch}, normalise): {inp * 1000:.1f} ms")
    load1 = os.getloadavg()[0]
    print(f"load average after: {load1:.2f}")
    if args.json:
        print(json.dumps({"threads": args.threads, "batch": args.batch, "load_before": load0,
                          "load_after": load1, "input_s": inp, "results": results}, indent=2))
    return 0
