#!/usr/bin/python3
"""DAgger rounds (Ross et al. 2011): drive with the current model, label the states it reaches
with the simulator's expert, add them to the data, retrain from the current weights; K rounds.

    dagger.py --model MODEL.yaml --rounds K --out DIR --data DATA [--data DATA2 ...]
              --collect "ARGS for gnm dataset collect" --train "ARGS for train.py"
              [--gnm PATH/TO/gnm] [--branches N]

Round r (1-based):
  1. gnm dataset collect ARGS --policy MODEL_r.yaml --recovery N --out DIR/round_r
         --dataset-suffix _round_r --seed S+r    (the model drives every route; each drive's N
                                                  states go to the expert: <robot>_dagger_round_r)
  2. train.py --data DATA ... --data DIR/round_1 ... --data DIR/round_r TRAIN_ARGS
         --init-from MODEL_r.pth --out-dir DIR/train_r --export DIR/model_r+1/gnm
MODEL_1 is --model (its weights, MODEL.pth beside the yaml, are the first --init-from); the last
round's bundle is DIR/model_K+1/gnm.yaml. Every round's data is kept (aggregation). Each step is
resumable: a finished collection or training (its bundle exists) is not redone.

Ground truth labels the data (the expert sees the world); the model drives only by its frames.
Exit codes: 0 done, 2 bad input, otherwise the failing step's.
"""
import argparse
import os
import shlex
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--model", required=True, help="the first learner's bundle (MODEL.yaml, with "
                   "MODEL.pth beside it)")
    p.add_argument("--rounds", type=int, default=1, help="DAgger rounds K")
    p.add_argument("--out", required=True, help="folder for every round's data, runs, models")
    p.add_argument("--data", action="append", default=[], help="data every round trains on too")
    p.add_argument("--collect", default="", help="arguments for gnm dataset collect (worlds, "
                   "robots, trajectories, ...), one string")
    p.add_argument("--train", default="", help="arguments for train.py (length, augmentation, "
                   "threads, ...), one string")
    p.add_argument("--branches", type=int, default=8, help="states of each drive the expert "
                   "labels (--recovery N of the collection)")
    p.add_argument("--seed", type=int, default=100, help="round r collects with seed S + r")
    p.add_argument("--gnm", default=os.path.join(HERE, "..", "build", "cli", "gnm"),
                   help="the gnm binary")
    a = p.parse_args(argv)
    if a.rounds < 1 or a.branches < 1:
        p.error("--rounds and --branches must be at least 1")
    weights = os.path.splitext(a.model)[0] + ".pth"
    if not os.path.isfile(a.model) or not os.path.isfile(weights):
        p.error(f"--model {a.model}: needs the bundle and its weights {weights}")
    if not os.access(a.gnm, os.X_OK):
        p.error(f"--gnm {a.gnm}: not an executable (build it first)")
    for flag, text in (("--collect", a.collect), ("--train", a.train)):
        for reserved in ("--out", "--policy", "--recovery", "--dataset-suffix", "--init-from",
                         "--out-dir", "--export", "--resume"):
            if reserved in shlex.split(text):
                p.error(f"{flag}: {reserved} is set by dagger.py")
    return a


def run(cmd):
    print("dagger: " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    rc = subprocess.call(cmd)
    if rc != 0:
        print(f"dagger: stopped, that step exited {rc}", file=sys.stderr)
        sys.exit(rc)


def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    os.makedirs(a.out, exist_ok=True)
    model = a.model
    rounds_data = []
    for r in range(1, a.rounds + 1):
        data = os.path.join(a.out, f"round_{r}")
        if not os.path.isfile(os.path.join(data, "data_config.yaml")):
            run([a.gnm, "dataset", "collect", *shlex.split(a.collect), "--policy", model,
                 "--recovery", str(a.branches), "--out", data, "--dataset-suffix", f"_round_{r}",
                 "--seed", str(a.seed + r)])
        rounds_data.append(data)
        bundle = os.path.join(a.out, f"model_{r + 1}", "gnm")
        if not os.path.isfile(bundle + ".yaml"):
            os.makedirs(os.path.dirname(bundle), exist_ok=True)
            cmd = [sys.executable, os.path.join(HERE, "train.py")]
            for d in a.data + rounds_data:
                cmd += ["--data", d]
            cmd += [*shlex.split(a.train), "--init-from", os.path.splitext(model)[0] + ".pth",
                    "--out-dir", os.path.join(a.out, f"train_{r}"), "--export", bundle]
            run(cmd)
        model = bundle + ".yaml"
        print(f"dagger: round {r} of {a.rounds} done: {model}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
