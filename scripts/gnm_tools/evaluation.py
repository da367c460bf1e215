"""Offline scores of a GNM on a held-out split: eval_offline.py's statistics and predictors.

The scores, the evaluation set and the relit figure are described in scripts/eval_offline.py's
docstring; main(argv) is that command. TorchPredictor runs a model in PyTorch (training calls
evaluate with it), BundlePredictor a bundle in OpenCV DNN as the C++ runtime does.
"""

import argparse
import json
import math
import os
import sys
import time
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from gnm_tools import dataset as gnm_dataset
from gnm_tools import sampling
from gnm_tools import preprocess as gnm_preprocess
from gnm_tools.network_input import to_network_input

TURN_THRESHOLD_DEG = 15.0


# ----------------------------------------------------------------------------------------------
# statistics

def rankdata(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n with ties given their average rank (scipy.stats.rankdata 'average')."""
    values = np.asarray(values, np.float64)
    order = np.argsort(values, kind="mergesort")
    ranks = np.empty(len(values), np.float64)
    sorted_vals = values[order]
    i = 0
    n = len(values)
    while i < n:
        j = i
        while j + 1 < n and sorted_vals[j + 1] == sorted_vals[i]:
            j += 1
        ranks[order[i:j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    return ranks


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman's rank correlation (Pearson on average ranks); NaN if either side is constant."""
    if len(a) < 2:
        return float("nan")
    ra, rb = rankdata(a), rankdata(b)
    ra -= ra.mean()
    rb -= rb.mean()
    den = math.sqrt(float((ra * ra).sum()) * float((rb * rb).sum()))
    return float((ra * rb).sum() / den) if den > 0 else float("nan")


def _pair_acc(near: np.ndarray, far: np.ndarray) -> Optional[tuple]:
    """(correct count with ties 1/2, pairs) for all near x far pairs: near < far is correct."""
    if len(near) == 0 or len(far) == 0:
        return None
    diff = far[None, :] - near[:, None]
    return float((diff > 0).sum() + 0.5 * (diff == 0).sum()), int(diff.size)


def distance_scores(ev: sampling.EvalSet, dist: np.ndarray, obs_ids: np.ndarray) -> Dict:
    """Pairwise accuracies and Spearman correlations of predicted distances dist [G]."""
    far_c = far_n = neg_c = neg_n = 0.0
    rhos, pooled_pred, pooled_true = [], [], []
    for m in obs_ids:
        sel = ev.goal_obs == m
        d_true, d_pred, neg = ev.goal_dist[sel], dist[sel], ev.goal_negative[sel]
        pos_true, pos_pred = d_true[~neg], d_pred[~neg]
        close = pos_pred[pos_true <= gnm_dataset.CLOSE_MAX]
        r = _pair_acc(close, pos_pred[pos_true >= gnm_dataset.FAR_MIN])
        if r:
            far_c, far_n = far_c + r[0], far_n + r[1]
        r = _pair_acc(close, d_pred[neg])
        if r:
            neg_c, neg_n = neg_c + r[0], neg_n + r[1]
        if len(pos_true) >= 3:
            rho = spearman(pos_pred, pos_true)
            if not math.isnan(rho):
                rhos.append(rho)
        pooled_pred.append(pos_pred)
        pooled_true.append(pos_true)
    pp = np.concatenate(pooled_pred) if pooled_pred else np.zeros(0)
    pt = np.concatenate(pooled_true) if pooled_true else np.zeros(0)
    acc_far = far_c / far_n if far_n else None
    acc_neg = neg_c / neg_n if neg_n else None
    both = [a for a in (acc_far, acc_neg) if a is not None]
    return {
        "pairwise_acc": float(np.mean(both)) if both else None,
        "pairwise_acc_far": acc_far,
        "pairwise_acc_negative": acc_neg,
        "pairs_far": int(far_n),
        "pairs_negative": int(neg_n),
        "spearman_per_obs": float(np.mean(rhos)) if rhos else None,
        "spearman_pooled": spearman(pp, pt) if len(pp) > 2 else None,
        "dist_mae": float(np.abs(pp - pt).mean()) if len(pp) else None,
    }


def _cos(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cosine similarity along the last axis, eps like torch.nn.functional.cosine_similarity."""
    na = np.maximum(np.linalg.norm(a, axis=-1), 1e-8)
    nb = np.maximum(np.linalg.norm(b, axis=-1), 1e-8)
    return (a * b).sum(-1) / (na * nb)


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson correlation, 0 where either side does not vary."""
    if len(a) < 2 or np.std(a) < 1e-12 or np.std(b) < 1e-12:
        return 0.0
    return float(np.corrcoef(a, b)[0, 1])


def waypoint_scores(ev: sampling.EvalSet, actions: np.ndarray, obs_ids: np.ndarray,
                    step_length: float) -> Dict:
    """Waypoint scores over goals 2..10 ahead of the given observations, and the baseline."""
    lo, hi = gnm_dataset.ACTION_RANGE
    in_obs = np.isin(ev.goal_obs, obs_ids)
    sel = in_obs & ~ev.goal_negative & (ev.goal_dist >= lo) & (ev.goal_dist <= hi)
    if not sel.any():
        return {}
    pred = actions[sel].astype(np.float64)
    label = ev.actions[ev.goal_obs[sel]].astype(np.float64)
    L = label.shape[1]
    end_err = np.linalg.norm(pred[:, -1, :2] - label[:, -1, :2], axis=-1)
    mean_err = np.linalg.norm(pred[:, :, :2] - label[:, :, :2], axis=-1).mean(1)
    cos = _cos(pred[:, :, :2], label[:, :, :2]).mean(1)
    heading = np.abs(sampling.wrap_angle(np.arctan2(pred[:, -1, 3], pred[:, -1, 2])
                                            - np.arctan2(label[:, -1, 3], label[:, -1, 2])))
    straight = np.zeros_like(label[:, :, :2])
    straight[:, :, 0] = step_length * np.arange(1, L + 1)
    base_end = np.linalg.norm(straight[:, -1] - label[:, -1, :2], axis=-1)
    base_cos = _cos(straight, label[:, :, :2]).mean(1)
    label_turn = np.arctan2(label[:, -1, 3], label[:, -1, 2])
    pred_turn = np.arctan2(pred[:, -1, 3], pred[:, -1, 2])
    turning = np.abs(label_turn) > math.radians(TURN_THRESHOLD_DEG)
    out = {
        "waypoint_pairs": int(sel.sum()),
        "waypoint_cos_sim": float(cos.mean()),
        "endpoint_error": float(end_err.mean()),
        "mean_waypoint_error": float(mean_err.mean()),
        "heading_error_deg": float(np.degrees(heading).mean()),
        "straight_endpoint_error": float(base_end.mean()),
        "straight_cos_sim": float(base_cos.mean()),
        "straight_step_length": float(step_length),
        "turn_fraction": float(turning.mean()),
        # Does the head follow the labels sideways at all? A head that always goes straight
        # scores 0 here whatever its endpoint error (which the forward terms dominate).
        "lateral_corr": _corr(pred[:, -1, 1], label[:, -1, 1]),
        "final_turn_corr": _corr(pred_turn, label_turn),
    }
    if out["straight_endpoint_error"] > 0:
        out["endpoint_gain_vs_straight"] = 1.0 - out["endpoint_error"] / \
            out["straight_endpoint_error"]
    if turning.any():
        out["endpoint_error_turns"] = float(end_err[turning].mean())
        out["straight_endpoint_error_turns"] = float(base_end[turning].mean())
        out["waypoint_cos_sim_turns"] = float(cos[turning].mean())
        # share of turning labels whose predicted final heading turns >= 1 degree their way
        out["turn_sign_agreement_turns"] = float(np.mean(
            (np.sign(pred_turn[turning]) == np.sign(label_turn[turning]))
            & (np.abs(pred_turn[turning]) >= math.radians(1.0))))
    return out


def mean_step_length(ev: sampling.EvalSet, obs_ids: np.ndarray) -> float:
    """Mean distance between consecutive label waypoints (the straight baseline's speed)."""
    xy = ev.actions[obs_ids, :, :2].astype(np.float64)
    xy = np.concatenate([np.zeros_like(xy[:, :1]), xy], 1)
    return float(np.linalg.norm(np.diff(xy, axis=1), axis=-1).mean()) if len(xy) else 0.0


def score(ev: sampling.EvalSet, data: gnm_dataset.SplitData, dist: np.ndarray,
          actions: Optional[np.ndarray]) -> Dict[str, Any]:
    """All scores, overall and per dataset (distances dist [G], actions [G, L, 4] or None)."""
    groups = {"all": np.arange(len(ev.obs_traj))}
    if len(data.specs) > 1:
        for i, s in enumerate(data.specs):
            ids = np.flatnonzero(ev.obs_dataset == i)
            if len(ids):
                groups[s.name] = ids
    out: Dict[str, Any] = {}
    for name, ids in groups.items():
        r: Dict[str, Any] = {"observations": int(len(ids))}
        r.update(distance_scores(ev, dist, ids))
        if actions is not None:
            if name == "all" and len(data.specs) > 1:
                # the straight baseline at each dataset's own mean speed, pooled
                r.update(_pooled_waypoints(ev, data, actions))
            else:
                r.update(waypoint_scores(ev, actions, ids, mean_step_length(ev, ids)))
        out[name] = r
    return out


def _pooled_waypoints(ev, data, actions) -> Dict[str, Any]:
    parts, weights = [], []
    for i in range(len(data.specs)):
        ids = np.flatnonzero(ev.obs_dataset == i)
        if len(ids):
            r = waypoint_scores(ev, actions, ids, mean_step_length(ev, ids))
            if r:
                parts.append(r)
                weights.append(r["waypoint_pairs"])
    if not parts:
        return {}
    out: Dict[str, Any] = {"waypoint_pairs": int(sum(weights))}
    keys = list(dict.fromkeys(k for p in parts for k in p))
    for key in keys:
        if key in ("waypoint_pairs", "straight_step_length", "endpoint_gain_vs_straight"):
            continue
        vals = [(p[key], w * (p["turn_fraction"] if key.endswith("_turns") else 1.0))
                for p, w in zip(parts, weights) if key in p]
        total = sum(w for _, w in vals)
        if total > 0:
            out[key] = float(sum(v * w for v, w in vals) / total)
    if out.get("straight_endpoint_error"):
        out["endpoint_gain_vs_straight"] = 1.0 - out["endpoint_error"] / \
            out["straight_endpoint_error"]
    return out



# ----------------------------------------------------------------------------------------------
# running models on the evaluation set

class TorchPredictor:
    """A gnm_tools.model.GNM in eval mode; the observation encoding is shared by its goals."""

    def __init__(self, model, channels_last: bool = True) -> None:
        import torch
        self.model = model
        self.channels_last = channels_last
        self.context_size = model.context_size
        self.len_traj_pred = model.len_traj_pred
        if channels_last:
            self.model = model.to(memory_format=torch.channels_last)

    def predict(self, obs_u8: np.ndarray, goal_u8: np.ndarray, goal_obs: np.ndarray):
        """obs_u8 [M, k+1, H, W, 3], goal_u8 [G, H, W, 3], goal_obs [G] -> dist [G], act."""
        import torch
        from gnm_tools import model as gnm_model
        fmt = torch.channels_last if self.channels_last else torch.contiguous_format
        was_training = self.model.training
        self.model.eval()
        device = next(self.model.parameters()).device      # CPU, or the trainer's GPU
        with torch.no_grad():
            obs = to_network_input(obs_u8, self.channels_last).to(device)
            enc = self.model.encode_observation(obs)
            idx = torch.from_numpy(goal_obs).to(device)
            goal = to_network_input(goal_u8[:, None], self.channels_last).to(device)
            stacked = torch.cat([obs[idx], goal], 1).contiguous(memory_format=fmt)
            dist, raw = self.model.predict_from_encoding(enc[idx], stacked)
            act = gnm_model.postprocess_action(raw, self.len_traj_pred, True)
        self.model.train(was_training)
        return dist[:, 0].float().cpu().numpy(), act.float().cpu().numpy()


class BundlePredictor:
    """A bundle NAME.yaml run with OpenCV DNN, as the C++ runtime runs it."""

    def __init__(self, yaml_path: str, threads: int = 2) -> None:
        from gnm_tools import opencv_bundle
        try:
            self.bundle, self.meta = opencv_bundle.OpenCVBundle.from_yaml(yaml_path, threads)
            self.context_size = int(self.meta["context_size"])
            self.len_traj_pred = int(self.meta["len_traj_pred"])
        except (KeyError, TypeError, ValueError, OSError) as e:
            raise gnm_dataset.DataError(f"{yaml_path}: not a complete GNM bundle ({e})") \
                from None
        except Exception as e:  # cv2.error: a graph OpenCV cannot import
            raise gnm_dataset.DataError(f"{yaml_path}: OpenCV cannot load the bundle's graphs "
                                        f"({str(e).strip().splitlines()[-1]})") from None

    def predict(self, obs_u8: np.ndarray, goal_u8: np.ndarray, goal_obs: np.ndarray):
        obs = to_network_input(obs_u8, channels_last=False).numpy()
        goal = to_network_input(goal_u8[:, None], channels_last=False).numpy()
        dist = np.zeros(len(goal_obs), np.float32)
        act = np.zeros((len(goal_obs), self.len_traj_pred, 4), np.float32)
        for m in np.unique(goal_obs):
            sel = np.flatnonzero(goal_obs == m)
            enc = self.bundle.encode(obs[m:m + 1])
            stacked = np.concatenate([np.repeat(obs[m:m + 1], len(sel), 0), goal[sel]], 1)
            d, _, a = self.bundle.predict(enc, stacked)
            dist[sel], act[sel] = d[:, 0], a
        return dist, act


def run_predictor(predictor, data: gnm_dataset.SplitData, sampler: sampling.Sampler,
                  ev: sampling.EvalSet, chunk: int = 8, goal_transform=None):
    """Predicted distance [G] and waypoints [G, L, 4] for every (observation, goal) pair;
    goal_transform(goals_u8, pair_ids), when given, changes the goal images first."""
    ctx = sampler.context_index(ev.obs_traj, ev.obs_time)
    dist = np.zeros(len(ev.goal_frame), np.float32)
    act = np.zeros((len(ev.goal_frame), predictor.len_traj_pred, 4), np.float32)
    for s in range(0, len(ev.obs_traj), chunk):
        obs_ids = np.arange(s, min(s + chunk, len(ev.obs_traj)))
        sel = np.flatnonzero((ev.goal_obs >= obs_ids[0]) & (ev.goal_obs <= obs_ids[-1]))
        goals = data.frames[ev.goal_frame[sel]]
        if goal_transform is not None:
            goals = goal_transform(goals, sel)
        d, a = predictor.predict(data.frames[ctx[obs_ids]], goals, ev.goal_obs[sel] - obs_ids[0])
        dist[sel], act[sel] = d, a
    return dist, act


def pixel_distances(ev: sampling.EvalSet, data: gnm_dataset.SplitData,
                    sampler: sampling.Sampler, goal_transform=None) -> np.ndarray:
    """Baseline distance: mean absolute difference of current frame and goal, per pair."""
    cur = sampler.traj_start[ev.obs_traj] + ev.obs_time
    out = np.zeros(len(ev.goal_frame), np.float32)
    for s in range(0, len(out), 512):
        a = data.frames[cur[ev.goal_obs[s:s + 512]]].astype(np.int16)
        b = data.frames[ev.goal_frame[s:s + 512]]
        if goal_transform is not None:
            b = goal_transform(b, np.arange(s, s + len(b)))
        b = b.astype(np.int16)
        out[s:s + 512] = np.abs(a - b).reshape(len(a), -1).mean(1)
    return out


RELIGHT_NOISE = 3.0  # --goal-noise default: levels of 0..255 at the network's input size


def goal_relighting(stops: float, noise: float, seed: int):
    """The goal_transform of the relit figure: photometric.relight_goals with fixed numbers."""
    from gnm_tools import photometric
    return lambda goals, pair_ids: photometric.relight_goals(goals, pair_ids, stops, noise, seed)


def evaluate(predictor, data: gnm_dataset.SplitData, sampler: sampling.Sampler,
             ev: sampling.EvalSet, pixel_baseline: bool = False,
             relight: Optional[Tuple[float, float, int]] = None) -> Dict[str, Any]:
    """Scores with the goals as recorded, and with relight = (stops, noise, seed) the same
    pairs with the goals relit (goal_relit)."""
    t0 = time.time()
    dist, act = run_predictor(predictor, data, sampler, ev)
    out = {"scores": score(ev, data, dist, act), "eval_seconds": round(time.time() - t0, 2)}
    if pixel_baseline:
        out["pixel_baseline"] = score(ev, data, pixel_distances(ev, data, sampler), None)
    if relight is not None:
        stops, noise, seed = relight
        transform = goal_relighting(stops, noise, seed)
        dist_r, act_r = run_predictor(predictor, data, sampler, ev, goal_transform=transform)
        relit: Dict[str, Any] = {"stops": stops, "noise": noise, "seed": seed,
                                 "scores": score(ev, data, dist_r, act_r)}
        before, after = (out["scores"]["all"].get("pairwise_acc"),
                         relit["scores"]["all"].get("pairwise_acc"))
        if before is not None and after is not None:
            relit["pairwise_acc_drop"] = before - after
        if pixel_baseline:
            relit["pixel_baseline"] = score(
                ev, data, pixel_distances(ev, data, sampler, transform), None)
        out["goal_relit"] = relit
    return out


# ----------------------------------------------------------------------------------------------
# command line

def load_predictor(path: str, threads: int):
    """(predictor, image_size, preprocess, waypoints_normalised, description) for MODEL."""
    if path.endswith((".yaml", ".yml")):
        if not os.path.isfile(path):
            raise gnm_dataset.DataError(f"{path}: no such bundle")
        p = BundlePredictor(path, threads)
        m = p.meta
        try:
            size = tuple(int(v) for v in m["image_size"])
            preprocess = gnm_preprocess.canonical_preprocess(m["preprocess"])
        except (KeyError, TypeError, ValueError) as e:
            raise gnm_dataset.DataError(f"{path}: bundle lacks a valid image_size / preprocess "
                                        f"({e})") from None
        return p, size, preprocess, bool(m.get("waypoints_normalised", True)), "bundle"
    from gnm_tools import checkpoint as gnm_checkpoint
    from gnm_tools import export
    try:
        loaded = gnm_checkpoint.load_checkpoint(path)
    except gnm_checkpoint.CheckpointError as e:
        raise gnm_dataset.DataError(str(e)) from None
    size = tuple(loaded.data.get("image_size") or (85, 64))
    preprocess, _ = export.choose_preprocess("auto", loaded)
    normalised = bool(loaded.data.get("waypoints_normalised", True))
    return TorchPredictor(loaded.model), size, preprocess, normalised, loaded.source_format


def _round(obj):
    if isinstance(obj, float):
        return None if math.isnan(obj) else round(obj, 4)
    if isinstance(obj, dict):
        return {k: _round(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_round(v) for v in obj]
    return obj


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        description="Offline GNM scores (pairwise distance accuracy, Spearman, waypoint "
                    "cosine / endpoint error, straight-ahead and pixel-difference baselines) "
                    "on a held-out split, as JSON.",
        epilog="Example: eval_offline.py runs/gnm/gnm.yaml --data DATA --split test "
               "--out scores.json")
    p.add_argument("model", help="checkpoint (.pth: this project's or official) or bundle .yaml")
    p.add_argument("--data", action="append", required=True,
                   help="DATA folder or data_config.yaml (repeatable)")
    p.add_argument("--datasets", type=lambda s: s.split(","), default=None,
                   help="comma-separated dataset names to score (default: all in --data)")
    p.add_argument("--split", default="test", help="split name (default test)")
    p.add_argument("--max-obs", type=int, default=500,
                   help="observations in the evaluation set (default 500)")
    p.add_argument("--negatives", type=int, default=2,
                   help="negative goals per observation (default 2)")
    p.add_argument("--seed", type=int, default=1234, help="evaluation-set seed (default 1234)")
    p.add_argument("--cross-view", action="store_true",
                   help="goals from the trajectories' second camera mount (view/): distances "
                        "across two placements of the camera, as a map recorded with one and a "
                        "robot driving with another")
    p.add_argument("--goal-relight", type=float, default=None, metavar="STOPS",
                   help="also score the pairs with each goal relit by +STOPS or -STOPS of "
                        "exposure and sensor noise (goal_relit; e.g. 1)")
    p.add_argument("--goal-noise", type=float, default=RELIGHT_NOISE, metavar="SIGMA",
                   help="noise of --goal-relight, levels of 0..255 (default %(default)s)")
    p.add_argument("--on-bad-data", choices=gnm_dataset.BAD_DATA_CHOICES, default="stop",
                   help="skip or stop at a bad trajectory (default stop)")
    p.add_argument("--cache-dir", default="auto",
                   help="frame cache folder (default DATA/.gnm_cache; 'none' disables)")
    p.add_argument("--no-pixel-baseline", action="store_true",
                   help="skip the pixel-difference baseline")
    p.add_argument("--threads", type=int, default=2, help="CPU threads (default 2)")
    p.add_argument("--out", default=None, help="write the JSON here as well as to stdout")
    p.add_argument("--omp-wait", choices=("passive", "active", "default"), default="passive",
                   help="OpenMP idle-thread policy (see train.py --help)")
    args = p.parse_args(argv)

    from gnm_tools.omp import set_omp_wait_policy
    set_omp_wait_policy(args.omp_wait)
    import torch
    torch.set_num_threads(max(1, args.threads))
    try:
        if args.max_obs < 1 or args.negatives < 0:
            raise gnm_dataset.DataError("--max-obs must be >= 1 and --negatives >= 0")
        if args.goal_relight is not None and not (0 < args.goal_relight <= 8):
            raise gnm_dataset.DataError("--goal-relight: expected stops in (0, 8]")
        if not (0 <= args.goal_noise <= 255):
            raise gnm_dataset.DataError("--goal-noise: expected levels in [0, 255]")
        predictor, size, preprocess, normalised, kind = load_predictor(args.model, args.threads)
        specs = gnm_dataset.load_specs(args.data, args.datasets)
        k = predictor.context_size
        min_len = max(gnm_dataset.min_trajectory_length(
            max(k, gnm_dataset.EVAL_MIN_HISTORY), predictor.len_traj_pred, s) for s in specs)
        data = gnm_dataset.load_split(specs, args.split, size, preprocess, args.on_bad_data,
                                      min_length=min_len,
                                      cache_dir=None if args.cache_dir == "none"
                                      else args.cache_dir,
                                      threads=args.threads, quiet=True)
        sampler = sampling.Sampler(data, k, predictor.len_traj_pred, normalised,
                                      min_history=gnm_dataset.EVAL_MIN_HISTORY)
        ev = sampling.build_eval_set(sampler, args.max_obs, args.negatives, args.seed,
                                        cross_view=args.cross_view)
    except gnm_dataset.DataError as e:
        print(f"eval_offline: error: {e}", file=sys.stderr)
        return 2
    relight = None if args.goal_relight is None else (args.goal_relight, args.goal_noise,
                                                       args.seed)
    result = evaluate(predictor, data, sampler, ev, not args.no_pixel_baseline, relight)
    report = {
        "model": os.path.abspath(args.model),
        "model_kind": kind,
        "runtime": "opencv-dnn" if kind == "bundle" else "pytorch",
        "split": args.split,
        "datasets": {s.name: s.record() for s in data.specs},
        "data": [os.path.abspath(d) for d in args.data],
        "image_size": list(size),
        "preprocess": preprocess,
        "context_size": k,
        "waypoint_units": "normalised (metric_waypoint_spacing)" if normalised else "metres",
        "eval_set": {"observations": int(len(ev.obs_traj)), "pairs": int(len(ev.goal_frame)),
                     "negatives_per_obs": args.negatives, "seed": args.seed,
                     "cross_view": args.cross_view},
        "skipped": data.skipped,
        **result,
    }
    text = json.dumps(_round(report), indent=2)
    print(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    return 0
