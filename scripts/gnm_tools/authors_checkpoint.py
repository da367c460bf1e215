"""Random GNM checkpoints pickled exactly as the authors' training code saves them.

main(argv) is make_authors_checkpoint.py's command; the file layout: its docstring. The authors'
module names exist in sys.modules only while a checkpoint is built and saved.
"""

import argparse
import contextlib
import sys
import types
import warnings

import numpy as np
import torch
from torch import nn
import torch.serialization

STYLES = {
    "drive-any-robot": ("gnm_train.models.gnm", "gnm_train.models.base_model"),
    "visualnav-transformer": ("vint_train.models.gnm.gnm", "vint_train.models.base_model"),
}


def _authors_classes(gnm_module: str, base_module: str):
    """BaseModel and GNM classes that pickle under the authors' module paths."""
    from torchvision.models._utils import _make_divisible
    from torchvision.models.mobilenetv2 import InvertedResidual
    from torchvision.ops.misc import ConvNormActivation

    def features(num_images: int, width: float, last_channel: int) -> nn.Sequential:
        table = [[1, 16, 1, 1], [6, 24, 2, 2], [6, 32, 3, 2], [6, 64, 4, 2], [6, 96, 3, 1],
                 [6, 160, 3, 2], [6, 320, 1, 1]]
        channels = _make_divisible(32 * width, 8)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # torchvision warns about ConvNormActivation
            layers = [ConvNormActivation(num_images * 3, channels, stride=2,
                                         norm_layer=nn.BatchNorm2d, activation_layer=nn.ReLU6)]
            for t, c, n, s in table:
                out = _make_divisible(c * width, 8)
                for i in range(n):
                    layers.append(InvertedResidual(channels, out, s if i == 0 else 1,
                                                   expand_ratio=t, norm_layer=nn.BatchNorm2d))
                    channels = out
            layers.append(ConvNormActivation(channels, last_channel, kernel_size=1,
                                             norm_layer=nn.BatchNorm2d,
                                             activation_layer=nn.ReLU6))
        return nn.Sequential(*layers)

    class BaseModel(nn.Module):
        def __init__(self, context_size=5, len_traj_pred=5, learn_angle=True):
            super().__init__()
            self.context_size = context_size
            self.learn_angle = learn_angle
            self.len_trajectory_pred = len_traj_pred
            self.num_action_params = 4 if learn_angle else 2

        def flatten(self, z):
            return torch.flatten(nn.functional.adaptive_avg_pool2d(z, (1, 1)), 1)

    class GNM(BaseModel):
        def __init__(self, context_size=5, len_traj_pred=5, learn_angle=True,
                     obs_encoding_size=1024, goal_encoding_size=1024, width=1.0,
                     last_channel=1280, goal_hidden=1024):
            super().__init__(context_size, len_traj_pred, learn_angle)
            self.obs_mobilenet = features(1 + context_size, width, last_channel)
            self.obs_encoding_size = obs_encoding_size
            self.compress_observation = nn.Sequential(
                nn.Linear(last_channel, obs_encoding_size), nn.ReLU())
            self.goal_mobilenet = features(2 + context_size, width, last_channel)
            self.goal_encoding_size = goal_encoding_size
            self.compress_goal = nn.Sequential(
                nn.Linear(last_channel, goal_hidden), nn.ReLU(),
                nn.Linear(goal_hidden, goal_encoding_size), nn.ReLU())
            self.linear_layers = nn.Sequential(
                nn.Linear(obs_encoding_size + goal_encoding_size, 256), nn.ReLU(),
                nn.Linear(256, 32), nn.ReLU())
            self.dist_predictor = nn.Sequential(nn.Linear(32, 1))
            self.action_predictor = nn.Sequential(
                nn.Linear(32, self.len_trajectory_pred * self.num_action_params))

        def forward(self, obs_img, goal_img):
            obs = self.compress_observation(self.flatten(self.obs_mobilenet(obs_img)))
            goal = self.goal_mobilenet(torch.cat([obs_img, goal_img], dim=1))
            goal = self.compress_goal(self.flatten(goal))
            z = self.linear_layers(torch.cat([obs, goal], dim=1))
            action = self.action_predictor(z).reshape(
                z.shape[0], self.len_trajectory_pred, self.num_action_params)
            xy = torch.cumsum(action[:, :, :2], dim=1)          # deltas -> waypoints
            if not self.learn_angle:
                return self.dist_predictor(z), xy
            angle = nn.functional.normalize(action[:, :, 2:], dim=-1)
            return self.dist_predictor(z), torch.cat([xy, angle], dim=2)

    BaseModel.__module__, BaseModel.__qualname__ = base_module, "BaseModel"
    GNM.__module__, GNM.__qualname__ = gnm_module, "GNM"
    BaseModel.__name__, GNM.__name__ = "BaseModel", "GNM"
    return BaseModel, GNM


@contextlib.contextmanager
def authors_modules(style: str):
    """Register the authors' module names in sys.modules for the duration of the block."""
    gnm_module, base_module = STYLES[style]
    base_cls, gnm_cls = _authors_classes(gnm_module, base_module)
    added = []
    for full, cls in ((gnm_module, gnm_cls), (base_module, base_cls)):
        parts = full.split(".")
        for i in range(1, len(parts) + 1):
            name = ".".join(parts[:i])
            if name not in sys.modules:
                sys.modules[name] = types.ModuleType(name)
                added.append(name)
        setattr(sys.modules[full], cls.__qualname__, cls)
    try:
        yield gnm_cls
    finally:
        for name in added:
            del sys.modules[name]


@contextlib.contextmanager
def cuda_location_tags(enabled: bool):
    """Make torch.save tag every storage "cuda:0", as a checkpoint saved on a GPU is."""
    original = torch.serialization.location_tag
    if enabled:
        torch.serialization.location_tag = lambda storage: "cuda:0"
    try:
        yield
    finally:
        torch.serialization.location_tag = original


def randomise(model: nn.Module, gen: torch.Generator) -> None:
    """Random BatchNorm affine terms and unit-gain normal Linear layers, so the outputs depend
    clearly on the input (default init gives near-constant heads); the action head's cos
    outputs get a +1.5 bias, like a trained head that mostly predicts "heading straight",
    so the (cos, sin) norms stay away from 0 where normalisation would magnify float noise."""
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, nn.BatchNorm2d):
                m.weight.uniform_(0.6, 1.4, generator=gen)
                m.bias.normal_(0.0, 0.1, generator=gen)
            elif isinstance(m, nn.Linear):
                m.weight.normal_(0.0, m.weight.shape[1] ** -0.5, generator=gen)
                m.bias.normal_(0.0, 0.01, generator=gen)
        head = model.action_predictor[0].bias
        if head.numel() % 4 == 0:
            head.view(-1, 4)[:, 2] += 1.5


def calibrate_batchnorm(model: nn.Module, context_size: int, gen: torch.Generator,
                        batches: int = 4, batch_size: int = 16) -> None:
    """Set BatchNorm running statistics to those of image-like inputs (train-mode passes).

    With untouched statistics (mean 0, var 1) eval-mode activations grow through the network
    until ReLU6 clips them all and every output is the same constant, which would make a
    parity test meaningless.
    """
    bns = [m for m in model.modules() if isinstance(m, nn.BatchNorm2d)]
    for bn in bns:
        bn.reset_running_stats()
        bn.momentum = None            # cumulative average over the calibration batches
    model.train()
    with torch.no_grad():
        for _ in range(batches):
            obs = image_like(batch_size, context_size + 1, gen)
            goal = image_like(batch_size, 1, gen)
            model(obs, goal)
    for bn in bns:
        bn.momentum = 0.1
        bn.num_batches_tracked.fill_(1000)
    model.eval()


def image_like(n: int, frames: int, gen: torch.Generator) -> torch.Tensor:
    """Random pixels, ImageNet-normalised like real 85x64 frames."""
    pix = torch.randint(0, 256, (n, frames, 3, 64, 85), generator=gen).float() / 255
    mean = torch.tensor([0.485, 0.456, 0.406]).view(3, 1, 1)
    std = torch.tensor([0.229, 0.224, 0.225]).view(3, 1, 1)
    return ((pix - mean) / std).reshape(n, frames * 3, 64, 85)


def build_checkpoint(args) -> dict:
    gen = torch.Generator().manual_seed(args.seed)
    torch.manual_seed(args.seed)
    with authors_modules(args.style) as gnm_cls:
        model = gnm_cls(args.context_size, args.len_traj_pred, True, args.encoding_size,
                        args.encoding_size, args.width, args.last_channel, args.encoding_size)
        randomise(model, gen)
        optimizer = torch.optim.Adam(model.parameters(), lr=5e-4)
        # one real training step, so the optimizer carries state as a real one does
        model.train()
        obs = image_like(2, args.context_size + 1, gen)
        goal = image_like(2, 1, gen)
        dist, action = model(obs, goal)
        (dist.square().mean() + action.square().mean()).backward()
        optimizer.step()
        optimizer.zero_grad()
        calibrate_batchnorm(model, args.context_size, gen)
        saved = model
        if args.data_parallel:
            saved = nn.DataParallel(model)
            saved.device_ids = [0, 1]
            saved.output_device = 0
            saved.src_device_obj = torch.device("cuda", 0)
        loss = np.float64(1.2345 + args.seed)
        ckpt = {"epoch": 7, "model": saved, "optimizer": optimizer}
        if args.style == "drive-any-robot":
            ckpt["avg_eval_loss"] = loss
        else:
            ckpt["avg_total_test_loss"] = loss
            ckpt["scheduler"] = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=30)
        with cuda_location_tags(not args.cpu_tags), warnings.catch_warnings():
            warnings.simplefilter("ignore")   # legacy format: "couldn't retrieve source code"
            torch.save(ckpt, args.out, _use_new_zipfile_serialization=not args.legacy_format)
        if args.probe_out:
            # the authors'-style module's own answers on fixed inputs, for a converter test
            obs = image_like(3, args.context_size + 1, gen)
            goal = image_like(3, 1, gen)
            with torch.no_grad():
                dist, action = model(obs, goal)
            np.savez(args.probe_out, obs=obs.numpy(), goal=goal.numpy(), dist=dist.numpy(),
                     action=action.numpy())
    return ckpt


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description="Write a random GNM checkpoint exactly the way the authors' training "
                    "code saves one.")
    p.add_argument("--out", required=True, help="checkpoint file to write (.pth)")
    p.add_argument("--width", type=float, default=0.25, help="MobileNetV2 width (default 0.25)")
    p.add_argument("--last-channel", type=int, default=None,
                   help="last conv channels (default: 1280 at width >= 1, else 256)")
    p.add_argument("--encoding-size", type=int, default=None,
                   help="obs/goal encoding and goal hidden size (default: 1024 at width >= 1, "
                        "else 128)")
    p.add_argument("--context-size", type=int, default=5)
    p.add_argument("--len-traj-pred", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--style", choices=sorted(STYLES), default="drive-any-robot",
                   help="whose training code to imitate (module path and dict keys)")
    p.add_argument("--data-parallel", action="store_true", help="wrap in nn.DataParallel")
    p.add_argument("--probe-out", metavar="F.npz",
                   help="also save inputs and this module's outputs (obs, goal, dist, action)")
    p.add_argument("--legacy-format", action="store_true",
                   help="torch's pre-1.6 serialisation (one pickle stream, no zip)")
    p.add_argument("--cpu-tags", action="store_true",
                   help="tag storages 'cpu' instead of 'cuda:0'")
    args = p.parse_args(argv)
    small = args.width < 1.0
    if args.last_channel is None:
        args.last_channel = 256 if small else 1280
    if args.encoding_size is None:
        args.encoding_size = 128 if small else 1024
    ckpt = build_checkpoint(args)
    model = ckpt["model"]
    n_params = sum(p.numel() for p in model.parameters())
    print(f"wrote {args.out}: {args.style} style, width {args.width}, last conv "
          f"{args.last_channel}, encodings {args.encoding_size}, context {args.context_size}, "
          f"horizon {args.len_traj_pred}{', DataParallel' if args.data_parallel else ''}"
          f"{'' if args.cpu_tags else ', storages tagged cuda:0'}; {n_params:,} parameters")
    return 0
