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

import sys

from gnm_tools.dagger import main

if __name__ == "__main__":
    sys.exit(main())
