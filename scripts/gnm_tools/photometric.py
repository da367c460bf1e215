"""Light that differs between the map and now: photometric augmentation and relighting.

A map is recorded on one day and driven on another. Drawing one colour jitter per sample and
applying it to the observation and the goal alike (train.py's original ``--augment``) never
shows the model a goal lit differently from the observation, and the shipped model's distances
go flat under a fraction of a stop (MODEL_CARD.md). Here the context's light and the goal's
light are drawn independently, each over +-``stops`` of exposure with a white-balance shift and
a contrast change, plus a little per frame within the context (auto-exposure hunting), then
blur and sensor noise; as a camera does it, in this order:

    v' = clip(gain * (contrast * v + (1 - contrast) * 127.5), 0, 255)     per channel
    v' = blur(v', sigma)              some images (a Gaussian's spread, see _blur_rows)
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
BLUR_SIGMA = (0.3, 0.8)            # pixels at the network input size (0.6-1.5 px at 160x120)
BOX_PASSES = 1                     # 3x3 box filters a blur mixes in (variance 2/3 px^2 each)
MID_GREY = 127.5

# Columns of a drawn image set: per channel scale and bias, then noise sigma and blur sigma.
_NOISE, _BLUR = -2, -1


def draw(rng: np.random.Generator, b: int, frames: int, stops: float = DEFAULT_STOPS,
         per_frame: bool = True) -> Tuple[np.ndarray, int]:
    """Light of b samples of ``frames`` frames each: (params float32 [b, 6 * frames + 2], the
    batch's noise seed). One exposure, white balance, contrast, blur and noise level per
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
    seed = int(rng.integers(0, 2 ** 62))
    params = np.concatenate([scale, bias, noise[:, None], blur[:, None]], 1).astype(np.float32)
    return params, seed


def _blur_rows(x, rows, sigma, torch) -> None:
    """In place: blur x[rows] ([B, H, W, C] raw values) by a mix of each image with its
    3x3-box-filtered copy (BOX_PASSES times), y = (1 - a) x + a box(x), a = 1.5 sigma^2 /
    BOX_PASSES: the spread (second moment) of a Gaussian of that sigma, up to 0.82 px a pass.
    Box filters run vectorised in channels_last; a Gaussian kernel per row and channel (a
    grouped convolution) measured 5-8x slower on the CPU."""
    import torch.nn.functional as F
    y = x[rows].permute(0, 3, 1, 2)                               # channels_last view
    box = y
    for _ in range(BOX_PASSES):
        box = F.avg_pool2d(box, 3, 1, 1, count_include_pad=False)
    a = (1.5 * sigma * sigma / BOX_PASSES).clamp(max=1.0).view(-1, 1, 1, 1)
    x[rows] = torch.lerp(y, box, a).permute(0, 2, 3, 1)


def apply(x, params, seeds, torch) -> None:
    """In place on x, float [B, H, W, 3F] raw 0..255 values (frames on the channel axis), with
    ``draw``'s params for those B rows (on any device) and seeds = int64 tensor [noise seed,
    rows of the whole batch, first row of x among them]: the noise is drawn for the whole batch
    and sliced, so a shard of the batch gets the rows the whole batch would."""
    c = x.shape[-1]
    b = x.shape[0]
    params = params.to(x.device, x.dtype)
    torch.addcmul(params[:, None, None, c:2 * c], x, params[:, None, None, :c], out=x)
    x.clamp_(0.0, 255.0)
    blur = params[:, _BLUR]
    rows = torch.nonzero(blur > 0).flatten()
    if len(rows):
        _blur_rows(x, rows, blur[rows], torch)
    seed, total, first = (int(v) for v in seeds.cpu().tolist())
    g = torch.Generator(device=x.device)
    g.manual_seed(seed)
    # (normal_ in place measured 3x faster than torch.randn with a generator on the CPU)
    noise = torch.empty((total,) + tuple(x.shape[1:]), device=x.device,
                        dtype=x.dtype).normal_(generator=g)[first:first + b]
    x.addcmul_(noise, params[:, _NOISE].view(b, 1, 1, 1))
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
