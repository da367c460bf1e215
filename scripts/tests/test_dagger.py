#!/usr/bin/python3
"""One DAgger round at toy size through the real tools (scripts/dagger.py): the shipped model
drives a small generated world, the expert labels the states it reached, train.py continues
from the model's weights for two steps on that data and exports the next bundle; a second run
redoes nothing; reserved arguments exit 2. It checks that the loop works, not the model.

    test_dagger.py --gnm PATH/TO/gnm [--workdir DIR] [--keep]

About 60 s on 2 cores.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
ROOT = os.path.dirname(SCRIPTS)
MODEL = os.path.join(ROOT, "examples", "models", "gnm_sim.yaml")
FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def dagger(gnm, out, *extra):
    cmd = [sys.executable, os.path.join(SCRIPTS, "dagger.py"), "--model", MODEL, "--rounds", "1",
           "--out", out, "--gnm", gnm, "--branches", "3",
           "--collect", "--generate 2 --world-size 10 --robots vizbot --trajectories 1 "
                        "--length 8 --test-fraction 0.5",
           "--train", "--steps 2 --batch 8 --threads 2 --eval-obs 16", *extra]
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--gnm", required=True)
    p.add_argument("--workdir", default=None)
    p.add_argument("--keep", action="store_true")
    a = p.parse_args()
    work = a.workdir or tempfile.mkdtemp(prefix="gnm_dagger_")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "dagger")
    r = dagger(a.gnm, out)
    check(r.returncode == 0, "one round runs (exit 0)")
    if r.returncode != 0:
        print(r.stdout[-4000:])
    cfg = os.path.join(out, "round_1", "data_config.yaml")
    text = open(cfg).read() if os.path.isfile(cfg) else ""
    check("vizbot_dagger_round_1:" in text, "the round's branches are the dataset "
          "vizbot_dagger_round_1")
    bundle = os.path.join(out, "model_2", "gnm")
    check(all(os.path.isfile(bundle + ext) for ext in (".yaml", ".pth", ".obs.onnx",
                                                        ".goal.onnx")),
          "the next model is exported with its weights (model_2/gnm.*)")
    check("--init-from" in r.stdout and "gnm_sim.pth" in r.stdout,
          "training continues from the learner's weights")
    again = dagger(a.gnm, out)
    check(again.returncode == 0 and "dataset collect" not in again.stdout
          and "train.py" not in again.stdout, "a finished round is not redone")
    bad = subprocess.run([sys.executable, os.path.join(SCRIPTS, "dagger.py"), "--model", MODEL,
                          "--out", os.path.join(work, "bad"), "--gnm", a.gnm,
                          "--collect", "--robots vizbot --policy x.yaml"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(bad.returncode == 2 and "--policy" in bad.stdout, "a reserved --collect argument "
          "exits 2 naming it")
    if not a.keep and not a.workdir:
        shutil.rmtree(work, ignore_errors=True)
    print("all passed" if not FAILURES else f"{len(FAILURES)} failed", flush=True)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
