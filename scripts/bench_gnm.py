#!/usr/bin/python3
"""Latency of the GNM in PyTorch eager and in OpenCV DNN (the exported bundle), same machine.

    bench_gnm.py [--checkpoint F.pth --bundle NAME.yaml] [--threads 2] [--batch 1,20]
                 [--repeats 20]

Without --checkpoint/--bundle a random full-size network (width 1.0, context 5, 8.66 M
parameters, make_authors_checkpoint.py) is saved and exported to a temporary directory first.
Each engine then runs in its own process (PyTorch's OpenMP pool and OpenCV's thread pool in one
process slow each other down badly on 2 cores, and the C++ runtime has only OpenCV). Note that
OpenMP's spinning barriers make PyTorch collapse (10x and worse) when other work competes for
the cores: benchmark on an otherwise idle machine. Milliseconds per call:
  torch pairs     model(obs[N], goal[N]): N (observation, goal) pairs, the authors' forward
  torch shared    encode_observation(obs[1]) + predict_from_encoding for N goals
  opencv pairs    obs graph at N + goal graph at N
  opencv shared   obs graph at 1 + goal graph at N (the runtime's localisation query)
as wall-clock median / min and process-CPU median over --repeats calls after two warm-up
calls (CPU time barely depends on other load; at --threads 1 it is the contention-free
latency); then OpenCV with N alternating between two sizes (a window that changes size between
steps) and each process's peak RSS.
"""

import sys

from gnm_tools.bench_latency import main

if __name__ == "__main__":
    sys.exit(main())
