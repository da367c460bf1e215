"""A training run's log.jsonl drawn to a PNG of curves (plot_run.py; the panels: its
docstring)."""

import argparse
import json
import os
import sys


def read_log(path: str):
    records = []
    with open(path, "r", encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                records.append(json.loads(line))
            except ValueError:
                raise ValueError(f"{path}:{n}: not a JSON line") from None
    return records


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Plot a train.py run's log.jsonl to PNG.")
    p.add_argument("run_dir", help="the run's --out-dir (or a log.jsonl file)")
    p.add_argument("--out", default=None, help="PNG path (default RUN_DIR/curves.png)")
    p.add_argument("--dpi", type=int, default=100)
    args = p.parse_args(argv)
    path = args.run_dir if args.run_dir.endswith(".jsonl") else os.path.join(args.run_dir,
                                                                             "log.jsonl")
    try:
        records = read_log(path)
    except OSError as e:
        print(f"plot_run: error: {path}: cannot be read ({e.strerror})", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"plot_run: error: {e}", file=sys.stderr)
        return 2
    train = [r for r in records if r.get("type") == "train"]
    if not train:
        print(f"plot_run: error: {path}: no train record (a run logs one every --log-every "
              "steps)", file=sys.stderr)
        return 2
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(path)), "curves.png")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["step"] for r in train]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    ax = axes[0][0]
    for key, label in (("loss", "total"), ("dist_loss", "distance MSE"),
                       ("action_loss", "action MSE")):
        ax.plot(steps, [r.get(key) for r in train], label=label)
    ax.set_yscale("log")
    ax.set_title("training loss")
    ax.set_xlabel("step")
    ax.legend()

    ax = axes[0][1]
    ax.plot(steps, [r.get("lr") for r in train], color="tab:purple", label="learning rate")
    ax.set_ylabel("learning rate")
    ax.set_xlabel("step")
    ax2 = ax.twinx()
    rate = [(r["step"], r["samples_s"]) for r in train if r.get("samples_s")]
    if rate:
        ax2.plot(*zip(*rate), color="tab:green", alpha=0.7, label="samples/s")
    ax2.set_ylabel("samples/s")
    ax.set_title("learning rate and throughput")

    evals = [r for r in records if r.get("type") == "eval"]
    splits = sorted({r.get("split", "test") for r in evals})
    ax = axes[1][0]
    ax3 = axes[1][1]
    for split in splits:
        rs = [r for r in evals if r.get("split", "test") == split]
        es = [r["step"] for r in rs]
        scores = [r.get("scores", {}).get("all", {}) for r in rs]
        for key, label in (("pairwise_acc_far", "pairwise far"),
                           ("pairwise_acc_negative", "pairwise negatives"),
                           ("spearman_per_obs", "Spearman")):
            ax.plot(es, [s.get(key) for s in scores], marker="o", label=f"{split}: {label}")
        ax3.plot(es, [s.get("endpoint_error") for s in scores], marker="o",
                 label=f"{split}: endpoint error")
        ax3.plot(es, [s.get("straight_endpoint_error") for s in scores], linestyle="--",
                 marker="x", label=f"{split}: straight-ahead baseline")
    ax.set_title("distance scores" if evals else "distance scores (no evaluation logged)")
    ax.set_xlabel("step")
    ax3.set_title("waypoints" if evals else "waypoints (no evaluation logged)")
    ax3.set_xlabel("step")
    if evals:
        ax.legend(fontsize=8)
        ax3.legend(fontsize=8)
    starts = [r.get("step", 0) for r in records if r.get("type") == "start"][1:]
    for a in (axes[0][0], axes[0][1], ax, ax3):
        for s in starts:
            a.axvline(s, color="grey", linestyle=":", linewidth=1)
    first = next((r for r in records if r.get("type") == "start"), {})
    cfg = first.get("config", {})
    fig.suptitle(f"{os.path.dirname(os.path.abspath(path))}: width {cfg.get('width', '?')}, "
                 f"batch {first.get('global_batch', '?')}, {first.get('world_size', 1)} "
                 f"process(es), {first.get('device', 'cpu')}; {steps[-1]} steps"
                 f"{', resumed ' + str(len(starts)) + 'x' if starts else ''}")
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=args.dpi)
    os.replace(tmp, out)
    print(out)
    return 0
