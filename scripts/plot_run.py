#!/usr/bin/python3
"""Draw a training run's curves from its log.jsonl to a PNG (matplotlib, python3-matplotlib).

    plot_run.py RUN_DIR [--out RUN_DIR/curves.png] [--dpi 100]

Panels: the loss terms (total, distance, action; log scale) against the step; the learning rate
and samples/s; the evaluation scores (pairwise accuracy far / negatives, Spearman per
observation, waypoint endpoint error against the straight-ahead baseline), one line per split.
Each resume (a "start" record after the first) is a dotted vertical line. Exit 0 with the PNG
written, 2 when the log is missing, unreadable or has no train record.
"""

import sys

from gnm_tools.run_plot import main

if __name__ == "__main__":
    sys.exit(main())
