"""uint8 frames -> the network's normalised float tensors, as the C++ runtime makes them.

Shared by training (batches.py) and evaluation: frames sit on the channel axis of NHWC tensors,
so the [B, 3F, H, W] tensors in channels_last memory format are views, not copies.
"""

import numpy as np

from gnm_tools import preprocess as gnm_preprocess


def frames_to_nhwc(frames_u8: np.ndarray):
    """uint8 [B, F, H, W, 3] frames -> float32 tensor [B, H, W, 3F] holding the raw 0..255.

    Frames sit on the channel axis (RGB of the oldest first), so [B, 3F, H, W] in channels_last
    memory format is a free view. (Measured on 2 cores: NumPy's uint8 transpose then one float
    copy beats torch's strided copy by ~2x.)
    """
    import torch
    b, f, h, w, _ = frames_u8.shape
    u8 = np.ascontiguousarray(frames_u8.transpose(0, 2, 3, 1, 4)).reshape(b, h, w, 3 * f)
    return torch.empty((b, h, w, 3 * f), dtype=torch.float32).copy_(torch.from_numpy(u8))


def normalisation_affine(frames: int):
    """(scale, bias), each [3 * frames]: (v / 255 - mean) / std = v * scale + bias per channel.

    Equal to the runtime's two-step float32 arithmetic within a few float32 ulps. Vectors as
    long as the channel axis (not 3) keep the multiply-add vectorised (~3x faster measured).
    """
    import torch
    mean = np.tile(np.asarray(gnm_preprocess.IMAGENET_MEAN, np.float64), frames)
    std = np.tile(np.asarray(gnm_preprocess.IMAGENET_STD, np.float64), frames)
    return (torch.from_numpy((1.0 / (255.0 * std)).astype(np.float32)),
            torch.from_numpy((-mean / std).astype(np.float32)))


def nhwc_to_network(x, channels_last: bool = True):
    """[B, H, W, C] -> [B, C, H, W]: a free view in channels_last memory format."""
    x = x.permute(0, 3, 1, 2)
    return x if channels_last else x.contiguous()


def to_network_input(frames_u8: np.ndarray, channels_last: bool = True):
    """uint8 [B, F, H, W, 3] frames -> normalised float tensor [B, 3F, H, W] (RGB per frame)."""
    import torch
    x = frames_to_nhwc(frames_u8)
    scale, bias = normalisation_affine(frames_u8.shape[1])
    return nhwc_to_network(torch.addcmul(bias, x, scale, out=x), channels_last)
