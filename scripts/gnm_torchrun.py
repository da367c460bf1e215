#!/usr/bin/python3
"""torchrun, with its arguments, working on Debian 12 (python3-torch 1.13 on Python 3.11).

    gnm_torchrun.py --nproc_per_node 2 train.py --data DATA --out-dir RUN ...
    gnm_torchrun.py --nnodes 2 --node_rank 0 --rdzv_backend c10d --rdzv_endpoint HOST:29400 \
        --nproc_per_node 4 train.py ...

Debian's /usr/bin/torchrun stops before starting any worker with "AttributeError: 'NoneType'
object has no attribute 'get'": torch 1.13 parses --redirects / --tee ("0" by default) by
iterating its Std IntFlag, and on Python 3.11 iterating a flag enum skips the values 0 (NONE)
and 3 (ALL). `torchrun -r 1 -t 1 ...` avoids it too (worker stdout then also goes to log files).
This launcher fixes the parse and runs torch.distributed.run.main unchanged: the same launcher,
rendezvous and elastic agent, not one of ours. Where torchrun is not broken it changes nothing.
"""

import sys

from gnm_tools.torchrun import main

if __name__ == "__main__":
    sys.exit(main())
