#!/usr/bin/python3
"""Check a dataset in the authors' format, or write a small synthetic one.

    gnm_dataset.py check DATA [DATA2 ...] [--splits train,test] [--json] ...
    gnm_dataset.py synth OUT [--datasets 2] [--trajectories 6] [--length 40] ...

check validates DATA and prints per-dataset statistics (exit 2 on bad data); synth writes a
small synthetic dataset (a reference for writers of the format, and the toy data of the pipeline
test). The format, the sampling and the frame cache: gnm_tools/dataset.py.
"""

import sys

from gnm_tools.dataset_cli import main

if __name__ == "__main__":
    sys.exit(main())
