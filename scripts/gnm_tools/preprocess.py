"""Image preprocessing for GNM bundles: the reference (the authors' libraries) and its spec.

A bundle's ``preprocess`` key names one of two pipelines. Both start from an 8-bit RGB image
(cv::imread / cv2.imread gives BGR: swap to RGB first) and end with a float32 [3, H, W] tensor
for one frame; frames are stacked on channels, context oldest first, current frame, then (for
the goal input) the goal image: obs_img = [f_{t-k}, ..., f_t], goal_img = [f_{t-k}, ..., f_t, g].

``crop_4_3_bicubic`` -- what visualnav-transformer's training does (resize_and_aspect_crop):
  1. Centre crop to 4:3 (torchvision.transforms.functional.center_crop on the PIL image):
       w > h:  crop_w = int(h * (4.0 / 3.0)), crop_h = h      (double multiply, truncate)
       else:   crop_w = w, crop_h = int(w / (4.0 / 3.0))      (double divide, truncate)
     If crop_w > w or crop_h > h (an image narrower than 4:3 but wider than tall), the image is
     first zero-padded (black) by left = (crop_w - w) // 2, right = (crop_w - w + 1) // 2 (and
     top/bottom the same way for the height); it then has exactly the crop size.
     Otherwise top = round_half_even((h - crop_h) / 2), left = round_half_even((w - crop_w) / 2)
     (Python's round; the halves are .5 exactly when the difference is odd) and the crop is
     rows [top, top + crop_h), columns [left, left + crop_w).
  2. Resize to image_size (W, H) with Pillow's BICUBIC (Image.resize's default), which is NOT
     OpenCV's INTER_CUBIC: it is an antialiased separable convolution whose kernel support
     grows with the downscale factor, in 8-bit fixed point, horizontal pass first. Exactly:
       for each axis with in size n, out size m (skip the pass when n == m):
         scale = n / m (double); fs = max(scale, 1); support = 2 * fs
         for output index i:  center = (i + 0.5) * scale
           xmin = max(0, (int)(center - support + 0.5))     (C cast: truncation toward 0)
           xmax = min(n, (int)(center + support + 0.5)) ; count = xmax - xmin
           w_j = cubic((j + xmin - center + 0.5) / fs), j = 0 .. count-1, a = -0.5:
             |x| < 1: ((a + 2)|x| - (a + 3))x^2 + 1 ; 1 <= |x| < 2: (((|x| - 5)|x| + 8)|x| - 4)a
           ww = sum w_j (in order, double); if ww != 0: w_j /= ww
           k_j = (int)(w_j * 2^22 + 0.5) if w_j >= 0 else (int)(w_j * 2^22 - 0.5)
         out = clamp(((1 << 21) + sum_j in[xmin + j] * k_j) >> 22, 0, 255)   (int32 sums,
         arithmetic shift), per channel; the horizontal pass writes uint8 rows (rounded and
         clamped as above), the vertical pass then reads those uint8 values.
     pil_bicubic_resize() below is this algorithm in NumPy, checked bit-exact against Pillow.
  3. to float: v / 255.0f (a float32 division, not a multiply by 1/255).
  4. ImageNet normalisation per channel c in float32: (v - mean[c]) / std[c], with
     mean = (0.485, 0.456, 0.406), std = (0.229, 0.224, 0.225) as float32 constants.

``resize_bilinear`` -- what drive-any-robot's deployment does (transform_images): no crop;
  1. to float: v / 255.0f.
  2. Bilinear resize of the float image to (W, H), torch.nn.functional.interpolate semantics
     (align_corners=False, no antialias), each axis independently, all in float32:
       scale = (float)n / (float)m; src = max(scale * (i + 0.5f) - 0.5f, 0)
       i0 = (int)src; l1 = src - i0; l0 = 1 - l1; i1 = i0 + (i0 < n - 1 ? 1 : 0)
       out[y][x] = ly0 * (lx0 * p[y0][x0] + lx1 * p[y0][x1]) + ly1 * (lx0 * p[y1][x0]
                   + lx1 * p[y1][x1])
     (Torch's kernel; an FMA-contracting compiler may differ from it by an ulp or so.)
  3. ImageNet normalisation as above.

``/usr/bin/python3 -m gnm_tools.preprocess`` in scripts/ checks the NumPy spec against Pillow /
torch and prints how far OpenCV's own resizers are from Pillow's bicubic.
"""

import argparse
import math
import sys
from typing import Sequence, Tuple

import numpy as np

IMAGE_ASPECT_RATIO = 4.0 / 3.0
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
CROP_4_3_BICUBIC = "crop_4_3_bicubic"
RESIZE_BILINEAR = "resize_bilinear"
PREPROCESS_METHODS = (CROP_4_3_BICUBIC, RESIZE_BILINEAR)
PREPROCESS_ALIASES = {"crop43_bicubic": CROP_4_3_BICUBIC, "crop_4_3_bicubic": CROP_4_3_BICUBIC,
                      "resize_bilinear": RESIZE_BILINEAR}

_PIL_PRECISION_BITS = 32 - 8 - 2
_BICUBIC_A = -0.5


class ImageError(ValueError):
    """An image file is missing, unreadable, or has the wrong shape."""


def parse_image_size(text: str) -> Tuple[int, int]:
    """--image-size WIDTHxHEIGHT (each at least 32) for argparse."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected WIDTHxHEIGHT, e.g. 85x64") from None
    if w < 32 or h < 32:
        raise argparse.ArgumentTypeError(f"'{text}': width and height must be >= 32")
    return w, h


def canonical_preprocess(name: str) -> str:
    try:
        return PREPROCESS_ALIASES[name]
    except KeyError:
        raise ValueError(f"unknown preprocess '{name}', expected one of "
                         f"{', '.join(sorted(PREPROCESS_ALIASES))}") from None


def load_image_rgb(path: str) -> np.ndarray:
    """Read an image file as uint8 RGB [H, W, 3] (OpenCV decoder, as the C++ runtime uses)."""
    import cv2
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise ImageError(f"{path}: cannot read as an image (missing file or unknown format)")
    return np.ascontiguousarray(img[:, :, ::-1])


def crop_box_4_3(width: int, height: int) -> Tuple[int, int]:
    """(crop_w, crop_h) of the authors' 4:3 centre crop for a width x height image."""
    if width > height:
        return int(height * IMAGE_ASPECT_RATIO), height
    return width, int(width / IMAGE_ASPECT_RATIO)


def center_crop(img: np.ndarray, crop_w: int, crop_h: int) -> np.ndarray:
    """torchvision's center_crop on an [H, W, C] array (zero padding when the crop is larger)."""
    h, w = img.shape[:2]
    if crop_w > w or crop_h > h:
        pad_l = (crop_w - w) // 2 if crop_w > w else 0
        pad_t = (crop_h - h) // 2 if crop_h > h else 0
        pad_r = (crop_w - w + 1) // 2 if crop_w > w else 0
        pad_b = (crop_h - h + 1) // 2 if crop_h > h else 0
        img = np.pad(img, ((pad_t, pad_b), (pad_l, pad_r), (0, 0)))
        h, w = img.shape[:2]
        if crop_w == w and crop_h == h:
            return img
    top = int(round((h - crop_h) / 2.0))
    left = int(round((w - crop_w) / 2.0))
    return img[top:top + crop_h, left:left + crop_w]


def _bicubic(x: float) -> float:
    x = abs(x)
    if x < 1.0:
        return ((_BICUBIC_A + 2.0) * x - (_BICUBIC_A + 3.0)) * x * x + 1
    if x < 2.0:
        return (((x - 5) * x + 8) * x - 4) * _BICUBIC_A
    return 0.0


def pil_bicubic_coeffs(in_size: int, out_size: int) -> Tuple[np.ndarray, np.ndarray]:
    """Pillow's fixed-point bicubic taps: (xmin [m], k [m, ksize] int64, zero padded)."""
    scale = in_size / out_size
    filterscale = max(scale, 1.0)
    support = 2.0 * filterscale
    ksize = int(math.ceil(support)) * 2 + 1
    xmins = np.zeros(out_size, np.int64)
    taps = np.zeros((out_size, ksize), np.int64)
    for xx in range(out_size):
        center = (xx + 0.5) * scale
        ss = 1.0 / filterscale
        xmin = max(0, int(center - support + 0.5))
        xmax = min(in_size, int(center + support + 0.5)) - xmin
        weights = [_bicubic((x + xmin - center + 0.5) * ss) for x in range(xmax)]
        ww = 0.0
        for w in weights:
            ww += w
        if ww != 0.0:
            weights = [w / ww for w in weights]
        for x, w in enumerate(weights):
            if w < 0:
                taps[xx, x] = int(-0.5 + w * (1 << _PIL_PRECISION_BITS))
            else:
                taps[xx, x] = int(0.5 + w * (1 << _PIL_PRECISION_BITS))
        xmins[xx] = xmin
    return xmins, taps


def _pil_pass(img: np.ndarray, out_size: int, axis: int) -> np.ndarray:
    """One Pillow resampling pass along axis (0 = rows, 1 = columns) of a uint8 [H, W, C]."""
    in_size = img.shape[axis]
    if in_size == out_size:
        return img
    xmins, taps = pil_bicubic_coeffs(in_size, out_size)
    ksize = taps.shape[1]
    src = np.moveaxis(img, axis, 0).astype(np.int64)
    padded = np.concatenate([src, np.zeros((ksize,) + src.shape[1:], np.int64)], axis=0)
    acc = np.full((out_size,) + src.shape[1:], 1 << (_PIL_PRECISION_BITS - 1), np.int64)
    for j in range(ksize):
        # taps beyond a row's count are zero, so reading past the image edge adds nothing
        rows = padded[xmins + j]
        acc += rows * taps[:, j].reshape((-1,) + (1,) * (src.ndim - 1))
    out = np.clip(acc >> _PIL_PRECISION_BITS, 0, 255).astype(np.uint8)
    return np.moveaxis(out, 0, axis)


def pil_bicubic_resize(img: np.ndarray, out_w: int, out_h: int) -> np.ndarray:
    """Pillow's Image.resize(BICUBIC) on a uint8 [H, W, C] array, reimplemented (the C++ spec)."""
    return _pil_pass(_pil_pass(img, out_w, axis=1), out_h, axis=0)


def _bilinear_axis(in_size: int, out_size: int):
    """Torch's taps: float32 scale, source index in double, float32 weights (measured)."""
    scale = float(np.float32(in_size) / np.float32(out_size))
    src = np.maximum(scale * (np.arange(out_size) + 0.5) - 0.5, 0.0)      # double
    i0 = src.astype(np.int64)
    l1 = np.clip(src - i0, 0.0, 1.0).astype(np.float32)
    l0 = (np.float32(1) - l1).astype(np.float32)
    i1 = i0 + (i0 < in_size - 1)
    if in_size == out_size:
        i0, i1 = np.arange(out_size), np.arange(out_size)
        l0, l1 = np.ones(out_size, np.float32), np.zeros(out_size, np.float32)
    return i0, i1, l0, l1


def bilinear_resize_chw(img: np.ndarray, out_w: int, out_h: int) -> np.ndarray:
    """torch bilinear (align_corners=False, no antialias) on float32 [C, H, W] (the C++ spec)."""
    _, h, w = img.shape
    y0, y1, ly0, ly1 = _bilinear_axis(h, out_h)
    x0, x1, lx0, lx1 = _bilinear_axis(w, out_w)
    ly0, ly1 = ly0[:, None], ly1[:, None]
    top = lx0 * img[:, y0][:, :, x0] + lx1 * img[:, y0][:, :, x1]
    bottom = lx0 * img[:, y1][:, :, x0] + lx1 * img[:, y1][:, :, x1]
    return (ly0 * top + ly1 * bottom).astype(np.float32)


def _normalise_chw(img: np.ndarray) -> np.ndarray:
    mean = np.asarray(IMAGENET_MEAN, np.float32)[:, None, None]
    std = np.asarray(IMAGENET_STD, np.float32)[:, None, None]
    return ((img - mean) / std).astype(np.float32)


def preprocess_frame(rgb: np.ndarray, image_size: Sequence[int], method: str) -> np.ndarray:
    """The reference: one uint8 RGB [H, W, 3] frame -> float32 [3, H', W'] with the authors'
    own libraries (Pillow + torchvision), image_size = (W', H')."""
    import torch.nn.functional as F
    import torchvision.transforms.functional as TF
    from PIL import Image

    _check_rgb(rgb)
    out_w, out_h = int(image_size[0]), int(image_size[1])
    method = canonical_preprocess(method)
    if method == CROP_4_3_BICUBIC:
        pil = Image.fromarray(rgb, "RGB")
        w, h = pil.size
        if w > h:
            pil = TF.center_crop(pil, (h, int(h * IMAGE_ASPECT_RATIO)))
        else:
            pil = TF.center_crop(pil, (int(w / IMAGE_ASPECT_RATIO), w))
        pil = pil.resize((out_w, out_h), Image.BICUBIC)
        tensor = TF.to_tensor(pil)
    else:
        tensor = TF.to_tensor(rgb)
        tensor = F.interpolate(tensor[None], size=(out_h, out_w), mode="bilinear",
                               align_corners=False)[0]
    tensor = TF.normalize(tensor, IMAGENET_MEAN, IMAGENET_STD)
    return tensor.numpy().astype(np.float32)


def preprocess_frame_spec(rgb: np.ndarray, image_size: Sequence[int], method: str) -> np.ndarray:
    """The same pipeline from the written algorithm only (NumPy), what C++ ports."""
    _check_rgb(rgb)
    out_w, out_h = int(image_size[0]), int(image_size[1])
    method = canonical_preprocess(method)
    if method == CROP_4_3_BICUBIC:
        h, w = rgb.shape[:2]
        cropped = center_crop(rgb, *crop_box_4_3(w, h))
        resized = pil_bicubic_resize(cropped, out_w, out_h)
        chw = resized.transpose(2, 0, 1).astype(np.float32) / np.float32(255)
    else:
        chw = rgb.transpose(2, 0, 1).astype(np.float32) / np.float32(255)
        chw = bilinear_resize_chw(chw, out_w, out_h)
    return _normalise_chw(chw)


def stack_frames(frames: Sequence[np.ndarray]) -> np.ndarray:
    """[3, H, W] frames (oldest first) -> one [1, 3 * len, H, W] network input."""
    return np.concatenate(frames, axis=0)[None].astype(np.float32)


def random_frames(rng: np.random.Generator, n: int, frames: int, h: int, w: int) -> np.ndarray:
    """n stacks of `frames` random RGB frames [n, 3 * frames, h, w], normalised like images."""
    pix = rng.integers(0, 256, size=(n, frames, 3, h, w)).astype(np.float32) / np.float32(255)
    mean = np.asarray(IMAGENET_MEAN, np.float32)[:, None, None]
    std = np.asarray(IMAGENET_STD, np.float32)[:, None, None]
    return ((pix - mean) / std).reshape(n, frames * 3, h, w).astype(np.float32)


def _check_rgb(rgb: np.ndarray) -> None:
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ImageError(f"expected a uint8 [H, W, 3] RGB image, got {rgb.dtype} "
                         f"{list(rgb.shape)}")


def test_image(width: int, height: int, seed: int = 0) -> np.ndarray:
    """A deterministic uint8 RGB test picture: gradients, edges, a disc, and noise."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    r = 255 * x / max(width - 1, 1)
    g = 255 * y / max(height - 1, 1)
    b = 127.5 + 127.5 * np.sin(x / 5.0) * np.cos(y / 7.0)
    img = np.stack([r, g, b], axis=2)
    img[(x // 16 + y // 16) % 2 == 0] *= 0.6                     # checkerboard edges
    disc = (x - width * 0.6) ** 2 + (y - height * 0.4) ** 2 < (min(width, height) * 0.2) ** 2
    img[disc] = (250, 30, 20)
    img += rng.normal(0, 12, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def _compare_resizers() -> None:
    """Print how OpenCV's resizers differ from Pillow bicubic at 160x120 -> 85x64."""
    import cv2
    from PIL import Image
    worst = {}
    for seed in range(5):
        rgb = test_image(160, 120, seed)
        cw, ch = crop_box_4_3(160, 120)
        crop = np.ascontiguousarray(center_crop(rgb, cw, ch))
        ref = np.asarray(Image.fromarray(crop).resize((85, 64), Image.BICUBIC))
        for name, flag in (("INTER_CUBIC", cv2.INTER_CUBIC), ("INTER_AREA", cv2.INTER_AREA),
                           ("INTER_LINEAR", cv2.INTER_LINEAR)):
            out = cv2.resize(crop, (85, 64), interpolation=flag)
            diff = np.abs(out.astype(int) - ref.astype(int))
            prev = worst.get(name, (0, 0.0))
            worst[name] = (max(prev[0], int(diff.max())), max(prev[1], float(diff.mean())))
    for name, (mx, mean) in worst.items():
        print(f"  cv2.{name:12s} vs PIL bicubic, 160x120 -> 85x64: max {mx} / 255 "
              f"(= {mx / 255 / min(IMAGENET_STD):.3f} after normalisation), mean {mean:.2f}")


def _self_check() -> int:
    from PIL import Image
    import torch
    import torch.nn.functional as F
    failures = 0
    sizes = [(160, 120), (640, 480), (1280, 720), (100, 90), (90, 100), (85, 64), (171, 128),
             (37, 300), (300, 37), (64, 48), (3000, 2000)]
    for i, (w, h) in enumerate(sizes):
        rgb = test_image(w, h, seed=i)
        cw, ch = crop_box_4_3(w, h)
        crop = np.ascontiguousarray(center_crop(rgb, cw, ch))
        for ow, oh in ((85, 64), (96, 96), (200, 150)):
            ref = np.asarray(Image.fromarray(crop).resize((ow, oh), Image.BICUBIC))
            ours = pil_bicubic_resize(crop, ow, oh)
            if not np.array_equal(ref, ours):
                failures += 1
                print(f"FAIL pil_bicubic_resize {w}x{h} -> {ow}x{oh}: max diff "
                      f"{np.abs(ref.astype(int) - ours).max()}")
            chw = rgb.transpose(2, 0, 1).astype(np.float32) / np.float32(255)
            tref = F.interpolate(torch.from_numpy(chw)[None], size=(oh, ow), mode="bilinear",
                                 align_corners=False)[0].numpy()
            err = float(np.abs(tref - bilinear_resize_chw(chw, ow, oh)).max())
            if err > 1e-6:
                failures += 1
                print(f"FAIL bilinear_resize_chw {w}x{h} -> {ow}x{oh}: max diff {err:g}")
        for method in PREPROCESS_METHODS:
            a = preprocess_frame(rgb, (85, 64), method)
            b = preprocess_frame_spec(rgb, (85, 64), method)
            err = float(np.abs(a - b).max())
            if a.shape != (3, 64, 85) or err > 1e-6:
                failures += 1
                print(f"FAIL {method} {w}x{h}: shape {a.shape}, spec differs by {err:g}")
    print(f"spec vs Pillow/torch on {len(sizes)} image sizes: "
          f"{'all equal' if not failures else f'{failures} failures'}")
    _compare_resizers()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(_self_check())
