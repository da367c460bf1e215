"""Light that differs between the map and now: photometric augmentation and relighting.

A map is recorded on one day and driven on another. Drawing one colour jitter per sample and
applying it to the observation and the goal alike (train.py's original ``--augment``) never
shows the model a goal lit differently from the observation, and the shipped model's distances
go flat under a fraction of a stop (MODEL_CARD.md). Here the context's light and the goal's
light are drawn independently, each over +-``stops`` of exposure with a white-balance shift and
a contrast change, plus a little per frame within the context (auto-exposure hunting), then
blur and sensor noise; as a camera does it, in this order:

    v' = clip(gain * (contrast * v + (1 - contrast) * 127.5), 0, 255)     per channel
    v' = gaussian_blur(v', sigma)                                          some images
    v' = clip(v' + N(0, noise^2), 0, 255)                                  every image

with v the 0..255 pixel at the network's input size and gain = 2^exposure * white balance,
exposure being in stops as the simulator's ``exposure`` degradation applies it (pixel values
times 2^stops, saturating). ``draw`` makes every random number on the CPU for a whole batch (so
that the rows one process of a data-parallel run takes are those one process would make) and
``apply`` runs on the training device. ``relight_goals`` is the offline evaluation's fixed
relighting (eval_offline.py --goal-relight).
"""

from typing import Tuple

import numpy as np

# The recipe (train.py --augment with --light-augment independent), per image or sample:
DEFAULT_STOPS = 1.0                # exposure uniform in +-stops
WHITE_BALANCE_LOG = 0.1            # per-channel gain exp(U(-w, w)): about +-10%
CONTRAST = (0.8, 1.2)              # about mid-grey
FRAME_STOPS = 0.1                  # each context frame's own exposure change, +-
FRAME_WHITE_BALANCE_LOG = 0.02     # and white balance, per channel
NOISE_SIGMA = (0.0, 4.0)           # sensor noise, 0..255 levels, uniform
BLUR_PROB = 0.3                    # share of images blurred
BLUR_SIGMA = (0.3, 1.0)            # pixels at the network input size
BLUR_TAPS = 7                      # kernel width (covers 3 sigma at the largest sigma)
MID_GREY = 127.5

# Columns of a drawn image set: per channel scale and bias, then noise sigma and blur sigma.
_NOISE, _BLUR = -2, -1


def draw(rng: np.random.Generator, b: int, frames: int, stops: float = DEFAULT_STOPS,
         per_frame: bool = True) -> Tuple[np.ndarray, np.ndarray]:
    """Light of b samples of ``frames`` frames each: (params float32 [b, 6 * frames + 2],
    noise seeds int64 [b]). One exposure, white balance, contrast, blur and noise level per
    sample; with per_frame, each frame's exposure and white balance move a little more."""
    exposure = rng.uniform(-stops, stops, (b, 1))
    wb = rng.uniform(-WHITE_BALANCE_LOG, WHITE_BALANCE_LOG, (b, 1, 3))
    contrast = rng.uniform(*CONTRAST, (b, 1, 1))
    if per_frame:
        exposure = exposure + rng.uniform(-FRAME_STOPS, FRAME_STOPS, (b, frames))
        wb = wb + rng.uniform(-FRAME_WHITE_BALANCE_LOG, FRAME_WHITE_BALANCE_LOG, (b, frames, 3))
    gain = np.exp2(np.broadcast_to(exposure, (b, frames)))[:, :, None] * np.exp(wb)
    scale = np.broadcast_to(gain * contrast, (b, frames, 3)).reshape(b, 3 * frames)
    bias = np.broadcast_to(gain * (1 - contrast) * MID_GREY, (b, frames, 3)).reshape(b, 3 * frames)
    noise = rng.uniform(*NOISE_SIGMA, b)
    blur = np.where(rng.random(b) < BLUR_PROB, rng.uniform(*BLUR_SIGMA, b), 0.0)
    seeds = rng.integers(0, 2 ** 62, b, dtype=np.int64)
    params = np.concatenate([scale, bias, noise[:, None], blur[:, None]], 1).astype(np.float32)
    return params, seeds


def _gaussian_kernels(sigma, torch):
    """[n, BLUR_TAPS] normalised 1-D Gaussians."""
    r = (BLUR_TAPS - 1) / 2
    t = torch.arange(BLUR_TAPS, dtype=sigma.dtype, device=sigma.device) - r
    k = torch.exp(-0.5 * (t[None, :] / sigma[:, None]) ** 2)
    return k / k.sum(1, keepdim=True)


def _blur_rows(x, rows, sigma, torch) -> None:
    """In place: separable Gaussian blur of x[rows] ([B, H, W, C] raw values), edges clamped."""
    import torch.nn.functional as F
    n, (h, w, c) = len(rows), x.shape[1:]
    k = _gaussian_kernels(sigma, torch)                         # [n, taps]
    k = k[:, None, :].expand(n, c, BLUR_TAPS).reshape(n * c, 1, BLUR_TAPS)
    pad = BLUR_TAPS // 2
    y = x[rows].permute(0, 3, 1, 2).reshape(1, n * c, h, w)    # one group per channel
    y = F.conv2d(F.pad(y, (pad, pad, 0, 0), mode="replicate"), k[:, :, None, :], groups=n * c)
    y = F.conv2d(F.pad(y, (0, 0, pad, pad), mode="replicate"), k[:, :, :, None], groups=n * c)
    x[rows] = y.reshape(n, c, h, w).permute(0, 2, 3, 1)


def apply(x, params, seeds, torch) -> None:
    """In place on x, float [B, H, W, 3F] raw 0..255 values (frames on the channel axis), with
    ``draw``'s params and seeds for those B rows (on any device)."""
    c = x.shape[-1]
    b = x.shape[0]
    params = params.to(x.device, x.dtype)
    torch.addcmul(params[:, None, None, c:2 * c], x, params[:, None, None, :c], out=x)
    x.clamp_(0.0, 255.0)
    blur = params[:, _BLUR]
    rows = torch.nonzero(blur > 0).flatten()
    if len(rows):
        _blur_rows(x, rows, blur[rows], torch)
    noise = params[:, _NOISE]
    seeds = seeds.cpu().tolist()
    for i in range(b):
        if float(noise[i]) <= 0:
            continue
        g = torch.Generator(device=x.device)
        g.manual_seed(int(seeds[i]))
        n = torch.randn(x.shape[1:], generator=g, device=x.device, dtype=x.dtype)
        x[i].add_(n, alpha=float(noise[i]))
    x.clamp_(0.0, 255.0)


def relight_goals(goals_u8: np.ndarray, pair_ids: np.ndarray, stops: float, noise: float,
                  seed: int) -> np.ndarray:
    """The offline evaluation's relit goals: each goal image (uint8 [G, H, W, 3]) one exposure
    of exactly +stops or -stops (the sign drawn per pair), then Gaussian noise of ``noise``
    levels, clipped and rounded to uint8. Pair p gets the same image whatever the batch it is
    in (its random numbers come from (seed, p))."""
    out = np.empty_like(goals_u8)
    for i, p in enumerate(np.asarray(pair_ids, np.int64)):
        rng = np.random.default_rng([seed, int(p)])
        sign = 1.0 if rng.random() < 0.5 else -1.0
        v = goals_u8[i].astype(np.float32) * np.float32(2.0 ** (sign * stops))
        if noise > 0:
            v += rng.normal(0.0, noise, v.shape).astype(np.float32)
        out[i] = np.clip(np.rint(v), 0, 255).astype(np.uint8)
    return out
