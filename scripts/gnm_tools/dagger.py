"""DAgger rounds behind dagger.py: collect with the current model (gnm dataset collect), then
train from its weights (train.py); the steps and how they resume: scripts/dagger.py's docstring.
"""

import argparse
import os
import shlex
import subprocess
import sys

from gnm_tools import SCRIPTS

DESCRIPTION = ("DAgger rounds (Ross et al. 2011): drive with the current model, label the "
               "states it reaches with the simulator's expert, add them to the data, "
               "retrain from the current weights; K rounds.")


def parse(argv):
    p = argparse.ArgumentParser(description=DESCRIPTION)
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
    p.add_argument("--gnm", default=os.path.join(SCRIPTS, "..", "build", "cli", "gnm"),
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
            cmd = [sys.executable, os.path.join(SCRIPTS, "train.py")]
            for d in a.data + rounds_data:
                cmd += ["--data", d]
            cmd += [*shlex.split(a.train), "--init-from", os.path.splitext(model)[0] + ".pth",
                    "--out-dir", os.path.join(a.out, f"train_{r}"), "--export", bundle]
            run(cmd)
        model = bundle + ".yaml"
        print(f"dagger: round {r} of {a.rounds} done: {model}", flush=True)
    return 0
