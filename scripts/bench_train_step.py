#!/usr/bin/python3
"""Time one GNM training step (forward + backward + Adam) on CPU for a few model sizes.

    bench_train_step.py [--batch 64] [--threads 2] [--steps 5] [--warmup 2]
                        [--configs 0.5/512/512,1.0/1280/1024] [--json]

Each config is WIDTH/LAST_CHANNEL/ENCODING_SIZE and is timed with and without channels_last.
Inputs are random 85x64 frames (context 5), so only the network is timed; the data path
(gathering uint8 frames and normalising) is timed separately as "input". Results go to stdout
(and JSON with --json) for docs/BENCHMARKS.md and the choice of train.py's defaults. The load
average is printed too: on a shared machine, a busy neighbour makes every wall time slower;
the process CPU time per step (all threads) is the steadier figure there, and with
--threads 1 it is what one idle core would take.
"""

import sys

from gnm_tools.bench_step import main

if __name__ == "__main__":
    sys.exit(main())
