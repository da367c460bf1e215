"""The GNM ("General Navigation Model", Shah et al.) network in PyTorch.

This is the conditioned ("early fusion") architecture of the paper and of the authors' released
checkpoints, written from the description in shared/GNM_FACTS.md. Parameter and buffer names
match the official state dict exactly, so the weights of gnm_large.pth & co. load with
``strict=True``:

    obs_mobilenet      MobileNetV2 ``features`` Sequential, input 3 * (context_size + 1) channels
    goal_mobilenet     MobileNetV2 ``features`` Sequential, input 3 * (context_size + 2) channels
                       (the observation channels followed by the goal image)
    compress_observation.0   Linear(last_channel, obs_encoding_size), then ReLU
    compress_goal.0 / .2     Linear(last_channel, goal_hidden_size), ReLU,
                             Linear(goal_hidden_size, goal_encoding_size), ReLU
    linear_layers.0 / .2     Linear(obs + goal encoding, 256), ReLU, Linear(256, 32), ReLU
    dist_predictor.0         Linear(32, 1)
    action_predictor.0       Linear(32, len_traj_pred * 4)

Each MobileNetV2 is the torchvision layout (no ``features.`` prefix): index 0 is Conv-BN-ReLU6
(``.0`` conv 3x3 stride 2, ``.1`` BatchNorm), indices 1..17 are inverted residual blocks whose
layers sit in a ``.conv`` Sequential, index 18 is a 1x1 Conv-BN-ReLU6 to ``last_channel``.
Global average pooling follows each encoder. The blocks are built here; torchvision is not
needed to run this file.

Width multiplier (an extension for CPU-sized variants; the official networks are width 1.0):
every channel count c of the standard table (32 for the stem, then the inverted-residual table)
becomes ``make_divisible(c * width, 8)``, torchvision's rounding rule. ``last_channel`` defaults
to torchvision's own rule ``make_divisible(1280 * max(1.0, width), 8)``, i.e. it stays 1280 for
thin networks, exactly what torchvision's MobileNetV2(width_mult=w) would build; pass it
explicitly to shrink the head as well (the CPU trial: width 0.5, last_channel 512,
obs/goal encoding 512, goal_hidden_size 512 gives about 2.2 M parameters).

Outputs. ``forward(obs_img, goal_img)`` behaves like the authors' forward: it returns
``dist`` [B, 1] and ``action`` [B, len_traj_pred, 4] whose x, y are cumulatively summed over the
horizon and whose (cos, sin) pairs are L2-normalised (x / max(||x||, 1e-12), as
torch.nn.functional.normalize). The exported ONNX graph stops before that post-processing
(``predict_from_encoding`` returns the raw head) and the runtime applies ``postprocess_action``.

Run ``/usr/bin/python3 -m gnm_tools.model`` in scripts/ for a self-check of the official layout
(638 state-dict entries, 8,663,797 trainable parameters).
"""

import math
from typing import Dict, List, Optional, Tuple

import torch
from torch import nn
import torch.nn.functional as F

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)

# MobileNetV2 inverted-residual table: expansion t, channels c, repeats n, first stride s.
INVERTED_RESIDUAL_SETTING = (
    (1, 16, 1, 1),
    (6, 24, 2, 2),
    (6, 32, 3, 2),
    (6, 64, 4, 2),
    (6, 96, 3, 1),
    (6, 160, 3, 2),
    (6, 320, 1, 1),
)
STEM_CHANNELS = 32
DEFAULT_LAST_CHANNEL = 1280
CHANNEL_DIVISOR = 8
TRUNK_HIDDEN = 256
TRUNK_OUT = 32
DEFAULT_GOAL_HIDDEN = 1024
NORMALIZE_EPS = 1e-12          # torch.nn.functional.normalize's default eps

OFFICIAL_STATE_DICT_ENTRIES = 638
OFFICIAL_TRAINABLE_PARAMETERS = 8_663_797


def make_divisible(value: float, divisor: int = CHANNEL_DIVISOR) -> int:
    """torchvision's channel rounding: nearest multiple of divisor, never below 90% of value."""
    new_value = max(divisor, int(value + divisor / 2) // divisor * divisor)
    if new_value < 0.9 * value:
        new_value += divisor
    return new_value


class ConvBNReLU6(nn.Sequential):
    """Conv2d (no bias) -> BatchNorm2d -> ReLU6; children named 0, 1, 2 like torchvision's."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int = 3,
                 stride: int = 1, groups: int = 1) -> None:
        padding = (kernel_size - 1) // 2
        super().__init__(
            nn.Conv2d(in_channels, out_channels, kernel_size, stride, padding,
                      groups=groups, bias=False),
            nn.BatchNorm2d(out_channels),
            nn.ReLU6(inplace=True),
        )
        self.out_channels = out_channels


class InvertedResidual(nn.Module):
    """MobileNetV2 block: [1x1 expand] -> 3x3 depthwise -> 1x1 linear projection (+ skip)."""

    def __init__(self, in_channels: int, out_channels: int, stride: int,
                 expand_ratio: int) -> None:
        super().__init__()
        if stride not in (1, 2):
            raise ValueError(f"stride must be 1 or 2, got {stride}")
        hidden = int(round(in_channels * expand_ratio))
        self.stride = stride
        self.use_res_connect = stride == 1 and in_channels == out_channels
        layers: List[nn.Module] = []
        if expand_ratio != 1:
            layers.append(ConvBNReLU6(in_channels, hidden, kernel_size=1))
        layers += [
            ConvBNReLU6(hidden, hidden, stride=stride, groups=hidden),
            nn.Conv2d(hidden, out_channels, 1, 1, 0, bias=False),
            nn.BatchNorm2d(out_channels),
        ]
        self.conv = nn.Sequential(*layers)
        self.out_channels = out_channels

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.use_res_connect:
            return x + self.conv(x)
        return self.conv(x)


def default_last_channel(width: float) -> int:
    """torchvision's last-conv rule for a width multiplier (1280 for every width <= 1)."""
    return make_divisible(DEFAULT_LAST_CHANNEL * max(1.0, width))


def block_channels(width: float) -> Tuple[int, List[int]]:
    """(stem channels, output channels of each of the 17 inverted-residual blocks)."""
    stem = make_divisible(STEM_CHANNELS * width)
    outs = []
    for _, c, n, _ in INVERTED_RESIDUAL_SETTING:
        outs += [make_divisible(c * width)] * n
    return stem, outs


def mobilenet_v2_features(in_channels: int, width: float = 1.0,
                          last_channel: Optional[int] = None) -> nn.Sequential:
    """The MobileNetV2 ``features`` Sequential for an in_channels-channel input.

    Initialised like torchvision's MobileNetV2 (the authors' encoder): Kaiming-normal fan-out
    convolutions, BatchNorm weight 1 / bias 0.
    """
    if last_channel is None:
        last_channel = default_last_channel(width)
    stem, _ = block_channels(width)
    layers: List[nn.Module] = [ConvBNReLU6(in_channels, stem, stride=2)]
    channels = stem
    for t, c, n, s in INVERTED_RESIDUAL_SETTING:
        out = make_divisible(c * width)
        for i in range(n):
            layers.append(InvertedResidual(channels, out, s if i == 0 else 1, t))
            channels = out
    layers.append(ConvBNReLU6(channels, last_channel, kernel_size=1))
    features = nn.Sequential(*layers)
    for m in features.modules():
        if isinstance(m, nn.Conv2d):
            nn.init.kaiming_normal_(m.weight, mode="fan_out")
        elif isinstance(m, nn.BatchNorm2d):
            nn.init.ones_(m.weight)
            nn.init.zeros_(m.bias)
    return features


def global_pool(x: torch.Tensor) -> torch.Tensor:
    """Global average pool to [B, C] (exports as ONNX GlobalAveragePool + Flatten)."""
    return torch.flatten(F.adaptive_avg_pool2d(x, (1, 1)), 1)


def postprocess_action(raw: torch.Tensor, len_traj_pred: int,
                       learn_angle: bool = True) -> torch.Tensor:
    """Raw action head [B, L * P] -> waypoints [B, L, P], as the authors' forward does.

    x, y (columns 0, 1) are cumulatively summed over the L steps; with learn_angle each
    (cos, sin) pair (columns 2, 3) is divided by max(its L2 norm, 1e-12).
    """
    params = 4 if learn_angle else 2
    action = raw.reshape(raw.shape[0], len_traj_pred, params)
    xy = torch.cumsum(action[:, :, :2], dim=1)
    if not learn_angle:
        return xy
    angle = F.normalize(action[:, :, 2:], dim=-1, eps=NORMALIZE_EPS)
    return torch.cat([xy, angle], dim=2)


class GNM(nn.Module):
    """The conditioned GNM: observation encoder, obs+goal encoder, MLP trunk, two heads."""

    def __init__(self, context_size: int = 5, len_traj_pred: int = 5, learn_angle: bool = True,
                 obs_encoding_size: int = 1024, goal_encoding_size: int = 1024,
                 width: float = 1.0, last_channel: Optional[int] = None,
                 goal_hidden_size: int = DEFAULT_GOAL_HIDDEN) -> None:
        super().__init__()
        if context_size < 0 or len_traj_pred < 1:
            raise ValueError("context_size must be >= 0 and len_traj_pred >= 1")
        if last_channel is None:
            last_channel = default_last_channel(width)
        self.context_size = context_size
        self.len_traj_pred = len_traj_pred
        self.learn_angle = learn_angle
        self.num_action_params = 4 if learn_angle else 2
        self.obs_encoding_size = obs_encoding_size
        self.goal_encoding_size = goal_encoding_size
        self.goal_hidden_size = goal_hidden_size
        self.width = width
        self.last_channel = last_channel

        self.obs_mobilenet = mobilenet_v2_features(3 * (context_size + 1), width, last_channel)
        self.compress_observation = nn.Sequential(
            nn.Linear(last_channel, obs_encoding_size),
            nn.ReLU(),
        )
        self.goal_mobilenet = mobilenet_v2_features(3 * (context_size + 2), width, last_channel)
        self.compress_goal = nn.Sequential(
            nn.Linear(last_channel, goal_hidden_size),
            nn.ReLU(),
            nn.Linear(goal_hidden_size, goal_encoding_size),
            nn.ReLU(),
        )
        self.linear_layers = nn.Sequential(
            nn.Linear(obs_encoding_size + goal_encoding_size, TRUNK_HIDDEN),
            nn.ReLU(),
            nn.Linear(TRUNK_HIDDEN, TRUNK_OUT),
            nn.ReLU(),
        )
        self.dist_predictor = nn.Sequential(nn.Linear(TRUNK_OUT, 1))
        self.action_predictor = nn.Sequential(
            nn.Linear(TRUNK_OUT, len_traj_pred * self.num_action_params))

    @property
    def obs_channels(self) -> int:
        return 3 * (self.context_size + 1)

    @property
    def goal_channels(self) -> int:
        return 3 * (self.context_size + 2)

    def config(self) -> Dict:
        """Constructor arguments; GNM(**model.config()) rebuilds the same architecture."""
        return {
            "context_size": self.context_size,
            "len_traj_pred": self.len_traj_pred,
            "learn_angle": self.learn_angle,
            "obs_encoding_size": self.obs_encoding_size,
            "goal_encoding_size": self.goal_encoding_size,
            "width": self.width,
            "last_channel": self.last_channel,
            "goal_hidden_size": self.goal_hidden_size,
        }

    def encode_observation(self, obs_img: torch.Tensor) -> torch.Tensor:
        """[B, 3(k+1), H, W] observation context -> [B, obs_encoding_size] embedding."""
        return self.compress_observation(global_pool(self.obs_mobilenet(obs_img)))

    def predict_from_encoding(self, obs_encoding: torch.Tensor, obs_goal_img: torch.Tensor
                              ) -> Tuple[torch.Tensor, torch.Tensor]:
        """Goal encoder + trunk + heads, given an observation embedding.

        obs_goal_img is [B, 3(k+2), H, W]: the observation channels with the goal appended.
        Returns dist [B, 1] and the raw action head [B, len_traj_pred * P] (no cumsum, no
        normalisation; see postprocess_action).
        """
        goal_encoding = self.compress_goal(global_pool(self.goal_mobilenet(obs_goal_img)))
        z = self.linear_layers(torch.cat([obs_encoding, goal_encoding], dim=1))
        return self.dist_predictor(z), self.action_predictor(z)

    def forward(self, obs_img: torch.Tensor, goal_img: torch.Tensor
                ) -> Tuple[torch.Tensor, torch.Tensor]:
        """Like the authors' forward: goal_img is the goal frame alone ([B, 3, H, W])."""
        obs_encoding = self.encode_observation(obs_img)
        dist, raw = self.predict_from_encoding(obs_encoding, torch.cat([obs_img, goal_img], 1))
        return dist, postprocess_action(raw, self.len_traj_pred, self.learn_angle)


def count_trainable_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


_CANDIDATE_WIDTHS = ([1.0, 0.5, 0.75, 0.25, 1.25, 1.5, 0.35, 1.4, 2.0]
                     + [round(0.05 * i, 2) for i in range(2, 61)]
                     + [round(0.01 * i, 2) for i in range(10, 301)])


def infer_config(state_dict: Dict[str, torch.Tensor]) -> Dict:
    """Recover GNM constructor arguments from a state dict's tensor shapes.

    learn_angle cannot be told from shapes alone (20 outputs = 5 x 4 or 10 x 2); it is taken
    as True, the official setting; override the result's "learn_angle" / "len_traj_pred" when
    the checkpoint says otherwise. The width is the first candidate multiplier that reproduces
    every encoder channel count (different multipliers can round to the same network; any one
    that matches builds identical tensors). Raises ValueError naming the missing or odd key.
    """
    def shape(key: str) -> torch.Size:
        if key not in state_dict:
            raise ValueError(f"state dict has no '{key}': not a GNM (conditioned) network")
        return state_dict[key].shape

    stem_w = shape("obs_mobilenet.0.0.weight")
    goal_stem_w = shape("goal_mobilenet.0.0.weight")
    if stem_w[1] % 3 or stem_w[1] < 3:
        raise ValueError(f"obs_mobilenet input has {stem_w[1]} channels, expected 3 * (k + 1)")
    context_size = stem_w[1] // 3 - 1
    if goal_stem_w[1] != stem_w[1] + 3:
        raise ValueError(f"goal_mobilenet input has {goal_stem_w[1]} channels, expected "
                         f"{stem_w[1] + 3} (observation channels + one goal image)")
    n_blocks = sum(n for _, _, n, _ in INVERTED_RESIDUAL_SETTING)
    block_outs = []
    for i in range(1, n_blocks + 1):
        # the projection conv is the second-last conv of the block's .conv Sequential
        key = f"obs_mobilenet.{i}.conv.2.weight" if i > 1 else "obs_mobilenet.1.conv.1.weight"
        block_outs.append(shape(key)[0])
    width = None
    for cand in _CANDIDATE_WIDTHS:
        stem, outs = block_channels(cand)
        if stem == stem_w[0] and outs == block_outs:
            width = cand
            break
    if width is None:
        raise ValueError(f"MobileNetV2 channels (stem {stem_w[0]}, blocks {block_outs}) match no "
                         "width multiplier of the standard table")
    last_channel = shape(f"obs_mobilenet.{n_blocks + 1}.0.weight")[0]
    obs_enc = shape("compress_observation.0.weight")
    goal_hidden = shape("compress_goal.0.weight")
    goal_enc = shape("compress_goal.2.weight")
    trunk0 = shape("linear_layers.0.weight")
    action = shape("action_predictor.0.weight")
    if trunk0[1] != obs_enc[0] + goal_enc[0]:
        raise ValueError(f"linear_layers.0 takes {trunk0[1]} inputs, expected "
                         f"{obs_enc[0]} + {goal_enc[0]}")
    if trunk0[0] != TRUNK_HIDDEN or shape("linear_layers.2.weight") != (TRUNK_OUT, TRUNK_HIDDEN):
        raise ValueError("trunk is not Linear(., 256) -> Linear(256, 32) as in GNM")
    if action[0] % 4:
        raise ValueError(f"action_predictor has {action[0]} outputs, expected len_traj_pred * 4")
    return {
        "context_size": int(context_size),
        "len_traj_pred": int(action[0] // 4),
        "learn_angle": True,
        "obs_encoding_size": int(obs_enc[0]),
        "goal_encoding_size": int(goal_enc[0]),
        "width": float(width),
        "last_channel": int(last_channel),
        "goal_hidden_size": int(goal_hidden[0]),
    }


def _self_check() -> None:
    model = GNM()
    sd = model.state_dict()
    n_params = count_trainable_parameters(model)
    print(f"GNM width 1.0, context 5, horizon 5: {len(sd)} state-dict entries, "
          f"{n_params:,} trainable parameters")
    assert len(sd) == OFFICIAL_STATE_DICT_ENTRIES, len(sd)
    assert n_params == OFFICIAL_TRAINABLE_PARAMETERS, n_params
    for key in ("obs_mobilenet.0.0.weight", "obs_mobilenet.0.1.running_var",
                "obs_mobilenet.1.conv.0.0.weight", "obs_mobilenet.2.conv.1.0.weight",
                "obs_mobilenet.18.0.weight", "goal_mobilenet.0.0.weight",
                "compress_observation.0.weight", "compress_goal.2.weight",
                "linear_layers.2.bias", "dist_predictor.0.weight", "action_predictor.0.bias"):
        assert key in sd, key
    assert sd["obs_mobilenet.0.0.weight"].shape == (32, 18, 3, 3)
    assert sd["goal_mobilenet.0.0.weight"].shape == (32, 21, 3, 3)
    assert sd["obs_mobilenet.18.0.weight"].shape == (1280, 320, 1, 1)
    assert infer_config(sd) == model.config(), infer_config(sd)

    small = GNM(width=0.5, last_channel=512, obs_encoding_size=512, goal_encoding_size=512,
                goal_hidden_size=512)
    print(f"GNM width 0.5, last conv 512, encodings 512: "
          f"{count_trainable_parameters(small):,} trainable parameters")
    assert infer_config(small.state_dict()) == small.config()

    model.eval()
    obs = torch.randn(2, 18, 64, 85)
    goal = torch.randn(2, 3, 64, 85)
    with torch.no_grad():
        dist, action = model(obs, goal)
        enc = model.encode_observation(obs)
        dist2, raw = model.predict_from_encoding(enc, torch.cat([obs, goal], 1))
    assert dist.shape == (2, 1) and action.shape == (2, 5, 4) and enc.shape == (2, 1024)
    assert torch.equal(dist, dist2)
    assert torch.allclose(action, postprocess_action(raw, 5))
    assert torch.allclose(action[:, :, 2:].norm(dim=-1), torch.ones(2, 5), atol=1e-6)
    assert not math.isnan(float(dist.sum()))
    print("self-check passed")


if __name__ == "__main__":
    _self_check()
