#!/usr/bin/python3
"""Train a GNM on datasets in the authors' format, on CPU or GPUs; export a bundle.

    train.py --data DATA [--data DATA2 ...] [--datasets a,b] --out-dir RUN
             [--width 0.5 --last-channel 512 --encoding-size 512] [--batch 64] [--lr 5e-4]
             [--lr-decay none|cosine] [--epochs N | --steps N | --time-budget-min M]
             [--no-context] [--unnormalised] [--augment [--light-augment independent|shared]]
             [--flip] [--turn-weight W]
             [--resume [RUN_DIR] | --init-from CKPT] [--seed S] [--threads 2]
             [--device auto|cpu|cuda[:N]] [--amp] [--workers N] [--checkpoint-every N]
    gnm_torchrun.py --nproc_per_node N [--nnodes M --rdzv_backend c10d
             --rdzv_endpoint HOST:PORT] train.py ...      (data-parallel; docs/TRAINING.md)
    train.py --resume RUN_DIR                            (continue a run as it was launched)

The recipe is the authors' (GNM_FACTS.md, "Training data and training"): observation = current
frame + 5 context frames; goals 0..20 samples ahead in the same trajectory (label = offset) or a
frame of another trajectory (label 20); actions = the next 5 ego-frame waypoints (x, y, cos, sin),
x, y divided by metric_waypoint_spacing; loss = alpha * 0.01 * MSE(distance) + (1 - alpha) *
MSE(actions), the action term only on goals 2..10 ahead; alpha 0.5; Adam, lr 5e-4. Sampling and
labels live in gnm_tools/dataset.py, scores in gnm_tools/evaluation.py (eval_offline.py).

CPU choices (measured with bench_train_step.py, batch 64, 2 threads): channels_last memory
format (1.5-1.8x faster than NCHW); width 0.5 / last conv 512 / encodings 512 by default (2.2 M
parameters, 1.8x faster a step than the official width-1.0 network, ~0.3 s a step on idle cores
per the trial in GNM_FACTS.md, ~10k steps an hour); OpenMP threads that sleep when idle
(--omp-wait passive: 5-9x faster than the default spin policy when other jobs share the cores).

An epoch is one pass over every observation of the train split (one random goal each). Every
batch is a function of (seed, step) alone: the epoch's permutation is seeded by (seed, epoch)
(a distributed sampler with per-epoch seeds), the goals and augmentation by (seed, step). So a
resumed run continues exactly where it stopped, loader workers make the batches the training
process would, and N processes each take their rows of the one-process batch: --batch is the
global batch, each process computes --batch / N rows, DDP averages the gradients and BatchNorm
takes its statistics over the global batch (--no-sync-bn: per process), so N processes compute
what one computes (tests/test_train_distributed.py checks 1e-5 after 20 steps). Rank 0 alone
logs, evaluates and writes; the others wait for it.

Outputs in --out-dir:

    checkpoint_latest.pth   this project's checkpoint format (gnm_tools/checkpoint.py), with the
                            optimizer state and what resuming needs (RNG states, AMP gradient
                            scaler, the partial log window); written atomically (temp file,
                            fsync, rename) each epoch, every --checkpoint-every steps, every
                            --checkpoint-min minutes, on Ctrl-C / SIGTERM and at the end.
                            --keep-epochs adds checkpoint_epochNNN.pth.
    run_args.json           the last launch's settings (for --resume RUN_DIR alone).
    log.jsonl               one JSON object a line: {"type": "train", ...} every --log-every
                            steps (loss terms, lr, step_s, samples_s), {"type": "eval", ...}
                            after each evaluation, "start" / "end" / "interrupted". On resume
                            the records past the checkpoint's step (work lost with a killed run)
                            are dropped, so every step is logged once. plot_run.py RUN_DIR draws
                            it to curves.png.
    NAME.pth                the final weights without optimizer state (~9 MB at the default
                            width): keep them beside the bundle for --init-from.
    NAME.yaml/.obs.onnx/.goal.onnx   the bundle (export_gnm.py), unless --no-export.
                            NAME is --export, default OUT_DIR/gnm.

Exit codes: 0 done, 1 export failed, 2 bad input (one line on stderr, before any training:
flags, --device cuda without CUDA, a --batch not divisible by the processes, a missing data
folder or split), 3 another process of a data-parallel run died or stopped answering for
--dist-timeout-s (one line; the last checkpoint is kept), 130 interrupted (a checkpoint was
written; rerun with --resume).
"""

import sys

from gnm_tools.training import main

if __name__ == "__main__":
    sys.exit(main())
