"""Batch indices -> the network's tensors and labels, augmented (train.py's batches).

InputMaker makes them in two halves, so that loader workers ship uint8 frames: ``prepare``
draws every random number and gathers the frames, ``finish`` relights, normalises, crops and
flips on the training device.
"""

from typing import Optional, Tuple

import numpy as np

from gnm_tools import sampling
from gnm_tools import network_input
from gnm_tools import photometric
from gnm_tools import preprocess as gnm_preprocess


class InputMaker:
    """Batch indices -> network tensors (obs [B, 3(k+1), H, W], goal [B, 3, H, W]) + labels.

    In two halves so that loader workers ship uint8 frames, not 4x larger floats:
    ``prepare`` (in the loader: the training process or a worker) gathers the frames as uint8
    NHWC ([B, H, W, 3F], frames on the channel axis, so that the channels_last tensors the
    network wants are views, not copies) and draws every random number; ``finish`` (in the
    training process, on its device) relights (or colour-jitters), normalises, crops and flips.
    ``maker(batch, rng, shard)`` does both on the CPU.
    """

    def __init__(self, frames: np.ndarray, args, torch) -> None:
        self.frames = frames
        self.torch = torch
        self.augment = args.augment
        # independent: the context's and the goal's light drawn apart (photometric.py);
        # shared: one colour jitter for the whole sample; None: no photometric augmentation.
        self.light = args.light_augment if args.augment else None
        self.light_stops = args.light_stops
        self.flip = args.flip
        self.turn_weight = args.turn_weight
        self.channels_last = not args.no_channels_last

    def __call__(self, batch: sampling.Batch, rng: np.random.Generator,
                 shard: Optional[Tuple[int, int]] = None):
        return self.finish(self.prepare(batch, rng, shard))

    def prepare(self, batch: sampling.Batch, rng: np.random.Generator,
                shard: Optional[Tuple[int, int]] = None) -> Tuple:
        """uint8 frames, labels and augmentation parameters of rows shard = (lo, hi) of the
        batch (all rows by default), as CPU tensors.

        The random augmentation parameters are drawn for the whole batch, in the same order
        whatever the shard, and then sliced: each process of a data-parallel run makes exactly
        its rows of the batch one process would make.
        """
        torch = self.torch
        b = len(batch.frame_index)
        lo, hi = shard if shard is not None else (0, b)
        jitter = self._draw_jitter(rng, b) if self.light == "shared" else None
        light = None
        if self.light == "independent":
            context_frames = batch.frame_index.shape[1] - 1
            light = (photometric.draw(rng, b, context_frames, self.light_stops, per_frame=True),
                     photometric.draw(rng, b, 1, self.light_stops, per_frame=False))
        crop = self._draw_crop(rng, b) if self.augment else None
        flip = (rng.random(b) < 0.5) if self.flip else None
        rows = slice(lo, hi)
        frames = self.frames[batch.frame_index[rows]]                 # [b, F, H, W, 3] uint8
        obs_u8, goal_u8 = (self._nhwc(frames[:, :-1]), self._nhwc(frames[:, -1:]))
        actions = batch.actions[rows].copy()
        empty = torch.zeros(0)
        scale = bias = empty
        if jitter is not None:
            scale, bias = self._jitter_tensors(*(v[rows] for v in jitter))
        obs_light = obs_seed = goal_light = goal_seed = empty
        if light is not None:
            (op, o_seed), (gp, g_seed) = light
            obs_light, goal_light = (torch.from_numpy(np.ascontiguousarray(v[rows]))
                                     for v in (op, gp))
            # the noise is drawn for the whole batch and sliced (photometric.apply)
            obs_seed, goal_seed = (torch.tensor([sd, b, lo], dtype=torch.int64)
                                   for sd in (o_seed, g_seed))
        crop_rows, theta = torch.zeros(0, dtype=torch.int64), empty
        if crop is not None:
            idx, c_scale, tx, ty = crop
            keep = (idx >= lo) & (idx < hi)
            crop_rows = torch.from_numpy(idx[keep] - lo)
            theta = torch.from_numpy(self._theta(c_scale[keep], tx[keep], ty[keep]))
        flip_rows = torch.zeros(0, dtype=torch.int64)
        if flip is not None:
            flip = flip[rows]
            if flip.any():
                flip_rows = torch.from_numpy(np.flatnonzero(flip))
                actions[flip, :, 1] *= -1
                actions[flip, :, 3] *= -1
        weight = np.where(batch.turning[rows], self.turn_weight, 1.0).astype(np.float32)
        return (obs_u8, goal_u8, torch.from_numpy(batch.distance[rows]),
                torch.from_numpy(actions), torch.from_numpy(batch.action_mask[rows] * weight),
                scale, bias, crop_rows, theta, flip_rows, obs_light, obs_seed, goal_light,
                goal_seed)

    def finish(self, prepared: Tuple, device=None, dtype=None) -> Tuple:
        """(obs, goal, distance, actions, weight) tensors on ``device`` (default: where the
        frames are) from ``prepare``'s output; images in ``dtype`` (default float32)."""
        torch = self.torch
        if device is not None and torch.device(device).type != "cpu":
            prepared = tuple(t.to(device, non_blocking=True) for t in prepared)
        (obs_u8, goal_u8, dist, actions, weight, scale, bias, crop_rows, theta, flip_rows,
         obs_light, obs_seed, goal_light, goal_seed) = prepared
        dtype = dtype or torch.float32
        dev = obs_u8.device
        obs, goal = (torch.empty(u8.shape, dtype=torch.float32, device=dev).copy_(u8)
                     for u8 in (obs_u8, goal_u8))
        jitter = (scale, bias) if scale.numel() else None
        relit = obs_light.numel() > 0
        for x, light, seeds in ((obs, obs_light, obs_seed), (goal, goal_light, goal_seed)):
            f = x.shape[-1] // 3
            if relit:
                photometric.apply(x, light, seeds, torch)   # on raw 0..255, then normalised
                sc, bi = (v.to(dev) for v in network_input.normalisation_affine(f))
            elif jitter is None:
                sc, bi = (v.to(dev) for v in network_input.normalisation_affine(f))
            else:
                sc, bi = (v.repeat(1, 1, 1, f) for v in jitter)
            torch.addcmul(bi, x, sc, out=x)
            if jitter is not None:
                lo_v, hi_v = (v.to(dev) for v in self._bounds(f))
                torch.maximum(x, lo_v, out=x)
                torch.minimum(x, hi_v, out=x)
        if len(crop_rows):
            self._random_crop(crop_rows, theta, obs, goal)
        if len(flip_rows):
            for x in (obs, goal):
                x[flip_rows] = x[flip_rows].flip(2)
        if dtype != torch.float32:
            obs, goal, dist, actions, weight = (t.to(dtype) for t in (obs, goal, dist, actions,
                                                                      weight))
        return (network_input.nhwc_to_network(obs, self.channels_last),
                network_input.nhwc_to_network(goal, self.channels_last), dist, actions, weight)

    def _nhwc(self, frames: np.ndarray):
        """uint8 [b, F, H, W, 3] -> uint8 tensor [b, H, W, 3F] (RGB of the oldest first)."""
        b, f, h, w, _ = frames.shape
        return self.torch.from_numpy(
            np.ascontiguousarray(frames.transpose(0, 2, 3, 1, 4)).reshape(b, h, w, 3 * f))

    def _bounds(self, frames: int):
        """Normalised values of pixel 0 and 255 per channel: jittered colours saturate there."""
        mean = np.tile(gnm_preprocess.IMAGENET_MEAN, frames)
        std = np.tile(gnm_preprocess.IMAGENET_STD, frames)
        return (self.torch.from_numpy((-mean / std).astype(np.float32)),
                self.torch.from_numpy(((1 - mean) / std).astype(np.float32)))

    @staticmethod
    def _draw_jitter(rng, b: int):
        """Per-sample brightness x0.8..1.2, contrast x0.8..1.2 about mid-grey and a colour cast
        (per-channel gain x0.9..1.1), the same for every frame of the sample."""
        bright = rng.uniform(0.8, 1.2, (b, 1))
        contrast = rng.uniform(0.8, 1.2, (b, 1))
        gain = rng.uniform(0.9, 1.1, (b, 3))
        return bright, contrast, gain

    def _jitter_tensors(self, bright, contrast, gain):
        """(scale, bias) [b, 1, 1, 3] folding the colour jitter into the ImageNet normalisation.

        Diagonal in colour so that it costs one multiply-add over the batch, like the plain
        normalisation: on x = v / 255 it is x' = g * (b * c * x + (1 - c) / 2), then clamped
        to [0, 1] (as a camera saturates).
        """
        torch = self.torch
        b = len(bright)
        mul = gain * bright * contrast / 255.0                          # on raw v
        add = gain * (1 - contrast) * 0.5
        mean = np.asarray(gnm_preprocess.IMAGENET_MEAN)
        std = np.asarray(gnm_preprocess.IMAGENET_STD)
        s = torch.from_numpy((mul / std).astype(np.float32)).view(b, 1, 1, 3)
        o = torch.from_numpy(((add - mean) / std).astype(np.float32)).view(b, 1, 1, 3)
        return s, o

    @staticmethod
    def _draw_crop(rng, b: int):
        """Half the samples get a crop of 85..100% of the image at a random place:
        (rows, scale, x shift, y shift)."""
        crop = np.flatnonzero(rng.random(b) < 0.5)
        n = len(crop)
        if not n:
            return crop, np.zeros(0), np.zeros(0), np.zeros(0)
        scale = rng.uniform(0.85, 1.0, n)
        tx = rng.uniform(-1, 1, n) * (1 - scale)
        ty = rng.uniform(-1, 1, n) * (1 - scale)
        return crop, scale, tx, ty

    @staticmethod
    def _theta(scale, tx, ty) -> np.ndarray:
        theta = np.zeros((len(scale), 2, 3), np.float32)
        theta[:, 0, 0] = scale
        theta[:, 1, 1] = scale
        theta[:, 0, 2] = tx
        theta[:, 1, 2] = ty
        return theta

    def _random_crop(self, crop_rows, theta, obs, goal) -> None:
        """In place: crop the given rows and resize back (bilinear), identical for all frames
        of a sample."""
        import torch.nn.functional as F
        b, h, w = obs.shape[:3]
        n = len(crop_rows)
        for x in (obs, goal):
            c = x.shape[3]
            grid = F.affine_grid(theta, [n, c, h, w], align_corners=False)
            out = F.grid_sample(x[crop_rows].permute(0, 3, 1, 2), grid, mode="bilinear",
                                padding_mode="border", align_corners=False)
            x[crop_rows] = out.permute(0, 2, 3, 1)
