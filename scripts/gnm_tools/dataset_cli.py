"""The command line of gnm_dataset.py: `check` validates a dataset and prints its statistics,
`synth` writes a small synthetic one."""

import argparse
import json
import math
import sys
from typing import Any, Dict, Optional, Sequence

import numpy as np

from gnm_tools import preprocess as gnm_preprocess
from gnm_tools.dataset import BAD_DATA_CHOICES, DataError, load_specs, load_split, write_synthetic_dataset
from gnm_tools.sampling import Sampler

def _cmd_check(args) -> int:
    specs = load_specs(args.data, args.datasets)
    report: Dict[str, Any] = {}
    for split in args.splits.split(","):
        data = load_split(specs, split, args.image_size, args.preprocess, args.on_bad_data,
                          cache_dir=None if args.no_cache else args.cache_dir,
                          threads=args.threads,
                          quiet=args.json)
        sampler = Sampler(data)
        per = {}
        for i, s in enumerate(data.specs):
            trajs = [t for t in data.trajectories if t.dataset == i]
            rows = np.flatnonzero(data.frame_dataset == i)
            step = []
            for tr in trajs:
                p = data.position[tr.start:tr.start + tr.length]
                step.append(np.linalg.norm(np.diff(p, axis=0), axis=1))
            step = np.concatenate(step) if step else np.zeros(0)
            ids = np.flatnonzero(sampler.traj_ds[sampler.sample_traj] == i)
            acts = sampler.action_labels(sampler.sample_traj[ids], sampler.sample_time[ids])
            turn = np.abs(np.arctan2(acts[:, -1, 3], acts[:, -1, 2])) > math.radians(15)
            per[s.name] = {"trajectories": len(trajs), "frames": int(len(rows)),
                           "observations": int(len(ids)),
                           "metric_waypoint_spacing": s.metric_waypoint_spacing,
                           "measured_mean_step_m": round(float(step.mean()), 4) if len(step)
                           else None,
                           "turn_fraction": round(float(turn.mean()), 4) if len(turn) else None}
        report[split] = {"datasets": per, "skipped": data.skipped}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for split, r in report.items():
            for name, d in r["datasets"].items():
                print(f"{split}/{name}: {d['trajectories']} trajectories, {d['frames']} frames, "
                      f"{d['observations']} observations; spacing {d['metric_waypoint_spacing']}"
                      f" m (measured {d['measured_mean_step_m']} m); "
                      f"{100 * (d['turn_fraction'] or 0):.0f}% turning > 15 deg")
            if r["skipped"]:
                print(f"{split}: skipped {len(r['skipped'])} item(s)")
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description="GNM datasets in the authors' format: check one, or "
                                            "write a synthetic one.")
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="validate DATA and print per-dataset statistics")
    c.add_argument("data", nargs="+", help="DATA folder(s) or data_config.yaml file(s)")
    c.add_argument("--datasets", type=lambda s: s.split(","), default=None,
                   help="comma-separated dataset names (default: all)")
    c.add_argument("--splits", default="train,test", help="splits to check (default train,test)")
    c.add_argument("--image-size", type=gnm_preprocess.parse_image_size, default=(85, 64))
    c.add_argument("--preprocess", default=gnm_preprocess.CROP_4_3_BICUBIC,
                   choices=gnm_preprocess.PREPROCESS_METHODS)
    c.add_argument("--on-bad-data", choices=BAD_DATA_CHOICES, default="stop")
    c.add_argument("--no-cache", action="store_true", help="do not read or write the cache")
    c.add_argument("--cache-dir", default="auto",
                   help="frame cache folder (default: DATA/.gnm_cache)")
    c.add_argument("--threads", type=int, default=2)
    c.add_argument("--json", action="store_true", help="print the statistics as JSON")
    s = sub.add_parser("synth", help="write a small synthetic dataset in the authors' format")
    s.add_argument("out", help="output DATA folder")
    s.add_argument("--datasets", type=int, default=2)
    s.add_argument("--trajectories", type=int, default=6, help="per dataset")
    s.add_argument("--length", type=int, default=40, help="frames per trajectory")
    s.add_argument("--image-size", type=gnm_preprocess.parse_image_size, default=(160, 120))
    s.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    try:
        if args.command == "check":
            return _cmd_check(args)
        path = write_synthetic_dataset(args.out, args.datasets, args.trajectories, args.length,
                                       args.image_size, args.seed)
        print(f"wrote {path}")
        return 0
    except DataError as e:
        print(f"gnm_dataset: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
