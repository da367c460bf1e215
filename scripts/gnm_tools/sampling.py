"""Sampling GNM training batches from loaded splits (gnm_tools.dataset), and the fixed
evaluation set every model is scored on."""

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from gnm_tools.dataset import ACTION_RANGE, DataError, MAX_DIST, SplitData, VIEW_DIR

def wrap_angle(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


@dataclass
class Batch:
    """Indices and labels of one batch (images are gathered separately: frames[frame_index])."""

    frame_index: np.ndarray    # int64 [B, k + 2]: context oldest first, current, goal
    distance: np.ndarray       # float32 [B]
    actions: np.ndarray        # float32 [B, L, 4]: x, y, cos dyaw, sin dyaw
    action_mask: np.ndarray    # float32 [B]: 1 for positives 2..10 ahead
    turning: np.ndarray        # bool [B]: |final dyaw| above the turn threshold
    negative: np.ndarray       # bool [B]


class Sampler:
    """The authors' sampling over a SplitData: observations, goals, distance and action labels."""

    def __init__(self, data: SplitData, context_size: int = 5, len_traj_pred: int = 5,
                 normalised: bool = True, negative_prob: float = 0.05,
                 max_dist: int = MAX_DIST, action_range: Tuple[int, int] = ACTION_RANGE,
                 turn_threshold_deg: float = 15.0, min_history: Optional[int] = None,
                 cross_view_prob: float = 0.0) -> None:
        self.data = data
        # Share of positive samples whose goal and observation come from two camera mounts
        # (where the trajectory has a second view; which side gets it is a coin flip).
        self.cross_view_prob = cross_view_prob
        self.k = context_size
        self.L = len_traj_pred
        self.normalised = normalised
        self.negative_prob = negative_prob
        self.max_dist = max_dist
        self.action_range = action_range
        self.turn_threshold = math.radians(turn_threshold_deg)
        history = self.k if min_history is None else max(self.k, min_history)
        self.ws = np.array([s.waypoint_spacing for s in data.specs], np.int64)
        scale = np.array([s.metric_waypoint_spacing * s.waypoint_spacing for s in data.specs])
        self.frame_scale = scale[data.frame_dataset] if normalised else np.ones(data.num_frames)
        traj_of, cur = [], []
        for ti, tr in enumerate(data.trajectories):
            spec = data.specs[tr.dataset]
            ws = spec.waypoint_spacing
            first = history * ws
            last = tr.length - 1 - self.L * ws - spec.end_slack
            if last < first:
                continue
            t = np.arange(first, last + 1)
            traj_of.append(np.full(len(t), ti, np.int64))
            cur.append(t)
        if not cur:
            raise DataError(f"no trajectory of the '{data.split}' split is long enough for "
                            f"context {self.k} and {self.L} waypoints")
        self.sample_traj = np.concatenate(traj_of)
        self.sample_time = np.concatenate(cur)
        self.traj_start = np.array([t.start for t in data.trajectories], np.int64)
        self.traj_len = np.array([t.length for t in data.trajectories], np.int64)
        self.traj_ds = np.array([t.dataset for t in data.trajectories], np.int64)
        self.traj_view = np.array([t.view_start for t in data.trajectories], np.int64)
        self.ds_trajs = [np.flatnonzero(self.traj_ds == i) for i in range(len(data.specs))]

    def __len__(self) -> int:
        return int(len(self.sample_traj))

    def max_goal(self, traj: np.ndarray, t: np.ndarray) -> np.ndarray:
        ws = self.ws[self.traj_ds[traj]]
        return np.minimum(self.max_dist, (self.traj_len[traj] - 1 - t) // ws)

    def negatives(self, traj: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Global frame index of a random frame of another trajectory, per sample."""
        out = np.empty(len(traj), np.int64)
        n_all = len(self.data.trajectories)
        for i, tr in enumerate(traj):
            pool = self.ds_trajs[self.traj_ds[tr]]
            if len(pool) > 1:
                other = pool[rng.integers(len(pool) - 1)]
                if other == tr:
                    other = pool[-1]
            elif n_all > 1:
                other = rng.integers(n_all - 1)
                if other >= tr:
                    other += 1
            else:
                other = tr      # a single trajectory: no true negative exists
            out[i] = self.traj_start[other] + rng.integers(self.traj_len[other])
        return out

    def context_index(self, traj: np.ndarray, t: np.ndarray) -> np.ndarray:
        """[B, k + 1] global frame indices: context oldest first, current last."""
        ws = self.ws[self.traj_ds[traj]]
        steps = np.arange(-self.k, 1)[None, :] * ws[:, None]
        return self.traj_start[traj][:, None] + t[:, None] + steps

    def action_labels(self, traj: np.ndarray, t: np.ndarray) -> np.ndarray:
        """[B, L, 4] ego-frame (x, y, cos dyaw, sin dyaw) of the next L samples."""
        ws = self.ws[self.traj_ds[traj]]
        g = self.traj_start[traj] + t
        fut = g[:, None] + np.arange(1, self.L + 1)[None, :] * ws[:, None]
        d = self.data.position[fut] - self.data.position[g][:, None, :]
        c, s = np.cos(self.data.yaw[g])[:, None], np.sin(self.data.yaw[g])[:, None]
        x = c * d[..., 0] + s * d[..., 1]
        y = -s * d[..., 0] + c * d[..., 1]
        scale = self.frame_scale[g][:, None]
        dyaw = self.data.yaw[fut] - self.data.yaw[g][:, None]
        return np.stack([x / scale, y / scale, np.cos(dyaw), np.sin(dyaw)], -1).astype(np.float32)

    def make_batch(self, samples: np.ndarray, rng: np.random.Generator) -> Batch:
        """Labels for the given sample ids (rows of sample_traj / sample_time), random goals."""
        traj = self.sample_traj[samples]
        t = self.sample_time[samples]
        n = len(samples)
        max_goal = self.max_goal(traj, t)
        offset = np.floor(rng.random(n) * (max_goal + 1)).astype(np.int64)
        negative = rng.random(n) < self.negative_prob
        ws = self.ws[self.traj_ds[traj]]
        goal = self.traj_start[traj] + t + offset * ws
        if negative.any():
            goal[negative] = self.negatives(traj[negative], rng)
        dist = np.where(negative, self.max_dist, offset).astype(np.float32)
        lo, hi = self.action_range
        mask = ((offset >= lo) & (offset <= hi) & ~negative).astype(np.float32)
        actions = self.action_labels(traj, t)
        final_dyaw = np.arctan2(actions[:, -1, 3], actions[:, -1, 2])
        index = np.concatenate([self.context_index(traj, t), goal[:, None]], 1)
        if self.cross_view_prob > 0:
            cross = (self.traj_view[traj] >= 0) & ~negative & (rng.random(n) < self.cross_view_prob)
            shift = self.traj_view[traj] - self.traj_start[traj]
            goal_side = rng.random(n) < 0.5
            rows = np.flatnonzero(cross & goal_side)
            index[rows, -1] += shift[rows]
            rows = np.flatnonzero(cross & ~goal_side)
            index[rows, :-1] += shift[rows, None]
        return Batch(index, dist, actions, mask, np.abs(final_dyaw) > self.turn_threshold,
                     negative)


# ----------------------------------------------------------------------------------------------
# a fixed evaluation set

@dataclass
class EvalSet:
    """Observations with every goal 0..max_dist ahead plus a few negatives each.

    Same observations for every model (context <= EVAL_MIN_HISTORY): ablations are comparable.
    """

    obs_traj: np.ndarray           # int64 [M]
    obs_time: np.ndarray           # int64 [M]
    goal_counts: np.ndarray        # int64 [M]: goals per observation (positives + negatives)
    goal_frame: np.ndarray         # int64 [G]: global frame index of each goal
    goal_obs: np.ndarray           # int64 [G]: which observation it belongs to
    goal_dist: np.ndarray          # int64 [G]: true offset, max_dist for negatives
    goal_negative: np.ndarray      # bool [G]
    actions: np.ndarray            # float32 [M, L, 4]
    obs_dataset: np.ndarray        # int64 [M]


def build_eval_set(sampler: Sampler, max_obs: int = 200, negatives: int = 2,
                   seed: int = 1234, cross_view: bool = False) -> EvalSet:
    """Choose up to max_obs observations (preferring ones with all 21 goals ahead), seeded.

    cross_view: only trajectories with a second view, and every positive goal is taken from
    that view (the observation from the frames): distances across two camera mounts.
    """
    rng = np.random.default_rng(seed)
    full = sampler.max_goal(sampler.sample_traj, sampler.sample_time) >= sampler.max_dist
    if cross_view:
        viewed = sampler.traj_view[sampler.sample_traj] >= 0
        if not viewed.any():
            raise DataError("cross-view evaluation: no trajectory of this split has a second "
                            f"view ({VIEW_DIR}/)")
        full &= viewed
    ids = np.flatnonzero(full)
    if len(ids) < max_obs:
        ids = np.flatnonzero(sampler.traj_view[sampler.sample_traj] >= 0) if cross_view else \
            np.arange(len(sampler))
    if len(ids) > max_obs:
        ids = np.sort(rng.choice(ids, max_obs, replace=False))
    traj, t = sampler.sample_traj[ids], sampler.sample_time[ids]
    max_goal = sampler.max_goal(traj, t)
    ws = sampler.ws[sampler.traj_ds[traj]]
    frames, owners, dists, negs, counts = [], [], [], [], []
    for m in range(len(ids)):
        offs = np.arange(max_goal[m] + 1)
        neg = sampler.negatives(np.full(negatives, traj[m]), rng) if negatives else \
            np.zeros(0, np.int64)
        base = sampler.traj_view[traj[m]] if cross_view else sampler.traj_start[traj[m]]
        frames.append(base + t[m] + offs * ws[m])
        frames.append(neg)
        dists.append(np.concatenate([offs, np.full(len(neg), sampler.max_dist)]))
        negs.append(np.concatenate([np.zeros(len(offs), bool), np.ones(len(neg), bool)]))
        owners.append(np.full(len(offs) + len(neg), m))
        counts.append(len(offs) + len(neg))
    return EvalSet(traj, t, np.array(counts, np.int64), np.concatenate(frames).astype(np.int64),
                   np.concatenate(owners).astype(np.int64), np.concatenate(dists).astype(np.int64),
                   np.concatenate(negs), sampler.action_labels(traj, t),
                   sampler.traj_ds[traj])
