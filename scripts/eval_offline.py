#!/usr/bin/python3
"""Offline scores of a GNM (checkpoint or exported bundle) on a held-out split, as JSON.

    eval_offline.py MODEL --data DATA [--data DATA2 ...] [--datasets a,b] [--split test]
                    [--max-obs 500] [--negatives 2] [--goal-relight 1] [--out scores.json]

MODEL is a checkpoint (this project's, or an official gnm_*.pth; read by gnm_tools/checkpoint.py
and run in PyTorch) or a bundle NAME.yaml (run through OpenCV DNN exactly as the C++ runtime runs
it). DATA is a folder with data_config.yaml in the authors' dataset format
(gnm_tools/dataset.py).

The evaluation set is fixed by a seed: up to --max-obs observations of the split (those with
all 21 goals 0..20 ahead when there are enough), each paired with every goal 0..20 samples
ahead in its trajectory plus --negatives frames of other trajectories. Observations need 5
past frames whatever the model's context size, so models with and without context are scored
on the same pairs. Scores (overall and per dataset):

  distance   pairwise_acc_far: a close goal (<= 10 ahead) predicted nearer than a far one
             (> 12 ahead) of the same observation, over all such pairs (ties count 1/2);
             pairwise_acc_negative: close goal vs a negative; pairwise_acc: their mean;
             spearman_per_obs: mean over observations of the Spearman correlation of predicted
             vs true distance over goals 0..20; spearman_pooled over all positive pairs;
             dist_mae on positives.
  waypoints  for goals 2..10 ahead (the action-loss range): waypoint_cos_sim, the cosine
             similarity of predicted vs true (x, y) per waypoint, averaged; endpoint_error and
             mean_waypoint_error (L2, normalised units: one unit = one sample's mean travel;
             metres for an --unnormalised model); heading_error_deg of the last waypoint;
             the same on turning observations (|final dyaw| > 15 deg) as *_turns;
             lateral_corr and final_turn_corr, the correlation of predicted vs true lateral
             offset and heading change of the last waypoint (0 for a head that never turns,
             however small its endpoint error), and turn_sign_agreement_turns, the share of
             turning observations whose prediction turns at least 1 degree the same way.
  goal relit with --goal-relight STOPS [--goal-noise SIGMA]: the same pairs again with every
             goal image one exposure of exactly +STOPS or -STOPS (the sign drawn per pair)
             plus Gaussian noise of SIGMA levels (default 3, at the network's input size),
             the context unchanged: light that differs between the map and now
             (gnm_tools/photometric.py). Reported as goal_relit.scores (and its pixel
             baseline) beside the unchanged-light scores, and goal_relit.pairwise_acc_drop.
  baselines  straight: every waypoint k straight ahead at k times the dataset's mean step
             length (measured on the evaluated observations): endpoint error and cosine;
             pixel: distance = mean absolute pixel difference between the current frame and
             the goal (same pairwise / Spearman scores), which easy worlds flatter.

Exit codes: 0 ok, 2 bad input (one line on stderr).
"""

import sys

from gnm_tools.evaluation import main

if __name__ == "__main__":
    sys.exit(main())
