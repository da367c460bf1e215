"""Read GNM checkpoints -- the authors' released ones and this project's own -- into model.GNM.

Official checkpoints (gnm_large.pth & co., and anything drive-any-robot / visualnav-transformer
training saves) are ``torch.save`` of a dict: {"epoch", "model", "optimizer", "avg_eval_loss"}
(drive-any-robot) or {"epoch", "model", "optimizer", "avg_total_test_loss", "scheduler"}
(visualnav-transformer). "model" is the whole pickled nn.Module, class
``gnm_train.models.gnm.GNM`` or ``vint_train.models.gnm.gnm.GNM``, possibly inside
``torch.nn.DataParallel``; inside it plain torchvision blocks. Storages may be tagged "cuda:N".
Unpickling that normally needs the authors' package; here a restricted Unpickler maps

  * the authors' classes (``gnm_train.*``, ``vint_train.*``), this project's ``gnm_tools.*``
    (``gnm_model.*`` before the package) and every ``torchvision.*`` class
    (ConvNormActivation, Conv2dNormActivation, InvertedResidual, ...) to empty nn.Module
    stand-ins that keep the unpickled children, parameters, buffers and plain attributes;
  * torch's own modules, optimizers, schedulers, tensors and storages, NumPy scalars and arrays,
    and a few builtins to themselves;
  * any other global (e.g. a third-party warmup scheduler) to an inert placeholder object:
    nothing outside torch / NumPy is imported or called while loading.

Then the stand-in's state_dict() (``module.`` prefix dropped) is loaded into model.GNM with
strict=True; the architecture (context size, horizon, width, encoding sizes) comes from the
tensor shapes (model.infer_config), cross-checked with the pickled attributes. A plain state
dict (under "model", "state_dict", "model_state", or as the whole file) is accepted too.

This project's checkpoints (the format the training script writes, ``save_project_checkpoint``)
are a dict of plain data -- dicts, lists, strings, numbers and tensors, no pickled classes --
so they load without this project's code (plain torch.load works):

  format          "gnm-project"
  format_version  1
  architecture    "gnm"
  config          model.GNM constructor arguments (GNM.config()): context_size,
                  len_traj_pred, learn_angle, obs_encoding_size, goal_encoding_size, width,
                  last_channel, goal_hidden_size
  model_state     the GNM state_dict (CPU tensors, official key names)
  data            how inputs were made: image_size [W, H], preprocess (crop_4_3_bicubic |
                  resize_bilinear), and what is known about the data: e.g. datasets (names),
                  data_mixture, metric_waypoint_spacing (float, or {dataset: metres}), frame
                  rate of the samples
  training        free-form facts: epoch, step, loss values, seed, git commit, wall time, ...
  optimizer_state optional: optimizer.state_dict(), to resume training
  optimizer       optional: optimizer class name, e.g. "Adam"

Errors (missing file, truncated zip, not a pickle, not a GNM) raise CheckpointError with one
line saying what was expected; command-line tools print it and exit 2.
"""

import os
import pickle
import warnings
import zipfile
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Optional

import torch
from torch import nn

from gnm_tools import model as gnm_model

PROJECT_FORMAT = "gnm-project"
PROJECT_FORMAT_VERSION = 1
AUTHOR_MODULE_PREFIXES = ("gnm_train", "vint_train")


class CheckpointError(Exception):
    """A checkpoint file cannot be used; the message says what was expected."""


class StandInModule(nn.Module):
    """Keeps an unpickled module's submodules, tensors and attributes, without its code."""

    stand_in_for = "?"

    def forward(self, *args, **kwargs):  # pragma: no cover - never called
        raise RuntimeError(f"stand-in for {self.stand_in_for} cannot run; load its state "
                           "dict into gnm_tools.model.GNM instead")


class Placeholder:
    """An inert object for any other class or function named in the pickle."""

    stand_in_for = "?"

    def __init__(self, *args, **kwargs):
        self.args = args
        self.kwargs = kwargs

    def __setstate__(self, state):
        self.state = state

    def __repr__(self):
        return f"<placeholder for {self.stand_in_for}>"


_STAND_INS: Dict[str, type] = {}
_SAFE_BUILTINS = {"set", "frozenset", "slice", "complex", "range", "bytearray", "bytes",
                  "list", "dict", "tuple", "int", "float", "bool", "str"}


def _stand_in(base: type, module: str, name: str) -> type:
    full = f"{module}.{name}"
    key = f"{base.__name__}:{full}"
    if key not in _STAND_INS:
        cls = type(name, (base,), {"stand_in_for": full, "__module__": __name__})
        _STAND_INS[key] = cls
    return _STAND_INS[key]


class RemappingUnpickler(pickle.Unpickler):
    """find_class as described in the module docstring; records what it stood in for."""

    remapped: set = set()
    placeholders: set = set()

    def find_class(self, module: str, name: str):
        top = module.split(".")[0]
        if top in AUTHOR_MODULE_PREFIXES or top in ("torchvision", "gnm_tools", "gnm_model"):
            RemappingUnpickler.remapped.add(f"{module}.{name}")
            return _stand_in(StandInModule, module, name)
        if top == "torch" and _torch_global_ok(module, name):
            return super().find_class(module, name)
        if top == "numpy" or (module, name) in (("collections", "OrderedDict"),
                                                ("collections", "defaultdict"),
                                                ("copyreg", "_reconstructor"),
                                                ("_codecs", "encode")):
            return super().find_class(module, name)
        if module in ("builtins", "__builtin__") and name in _SAFE_BUILTINS:
            return super().find_class(module, name)
        RemappingUnpickler.placeholders.add(f"{module}.{name}")
        return _stand_in(Placeholder, module, name)


def _torch_global_ok(module: str, name: str) -> bool:
    """Torch classes (modules, optimizers, schedulers), tensor rebuilders, dtypes, storages."""
    if module == "torch._utils":
        return name.startswith("_rebuild")
    if module == "torch":
        return name in ("Size", "device") or "Storage" in name or isinstance(
            getattr(torch, name, None), torch.dtype)
    if module.startswith(("torch.nn.modules", "torch.nn.parallel", "torch.nn.parameter",
                          "torch.optim", "torch.storage")):
        try:
            obj = getattr(__import__(module, fromlist=[name]), name)
        except (ImportError, AttributeError):
            return False
        return isinstance(obj, type)
    return False


class _PickleModule:
    """What torch.load needs from a pickle_module: Unpickler and load."""

    Unpickler = RemappingUnpickler

    @staticmethod
    def load(file, **kwargs):
        return RemappingUnpickler(file, **kwargs).load()


@dataclass
class LoadedCheckpoint:
    model: gnm_model.GNM                  # eval mode, CPU
    config: Dict[str, Any]                # GNM constructor arguments
    source_format: str    # "official" | "gnm-project" | "state_dict" | "pickled-module"
    source_class: Optional[str] = None    # e.g. gnm_train.models.gnm.GNM
    data_parallel: bool = False
    epoch: Optional[int] = None
    loss: Optional[Dict[str, float]] = None
    data: Dict[str, Any] = field(default_factory=dict)
    training: Dict[str, Any] = field(default_factory=dict)
    notes: list = field(default_factory=list)


def _torch_load(path: str) -> Any:
    """torch.load(path, map_location="cpu", pickle_module=<remapping>).

    Debian's torch 1.13.0a0 ignores pickle_module in torch.load (it resets it to pickle when
    weights_only is False), so the zip and legacy readers behind torch.load are called
    directly where they exist (torch 1.13 - 2.x); otherwise torch.load is used.
    """
    ser = torch.serialization
    with warnings.catch_warnings():
        # legacy files warn that the stand-ins' source code differs from the pickled one's
        warnings.simplefilter("ignore")
        if not all(hasattr(ser, n) for n in ("_load", "_legacy_load", "_open_zipfile_reader")):
            return torch.load(path, map_location="cpu", pickle_module=_PickleModule)
        with open(path, "rb") as f:
            if zipfile.is_zipfile(f):
                f.seek(0)
                with ser._open_zipfile_reader(f) as archive:
                    return ser._load(archive, "cpu", _PickleModule, encoding="utf-8")
            f.seek(0)
            return ser._legacy_load(f, "cpu", _PickleModule, encoding="utf-8")


def _read(path: str) -> Any:
    if not os.path.exists(path):
        raise CheckpointError(f"{path}: no such file (expected a GNM checkpoint .pth)")
    if os.path.isdir(path):
        raise CheckpointError(f"{path}: is a directory (expected a GNM checkpoint .pth file)")
    if os.path.getsize(path) == 0:
        raise CheckpointError(f"{path}: empty file (expected a GNM checkpoint .pth)")
    RemappingUnpickler.remapped = set()
    RemappingUnpickler.placeholders = set()
    expected = ("expected a torch.save checkpoint: a zip archive holding data.pkl "
                "(or the legacy pickle format)")
    with open(path, "rb") as f:
        head = f.read(4)
    if head.startswith(b"PK") and not zipfile.is_zipfile(path):
        raise CheckpointError(f"{path}: truncated or damaged zip archive ({expected})")
    if not head.startswith(b"PK") and not head.startswith(b"\x80"):
        raise CheckpointError(f"{path}: neither a zip archive nor a pickle, so not a PyTorch "
                              f"checkpoint ({expected})")
    try:
        return _torch_load(path)
    except (RuntimeError, EOFError, pickle.UnpicklingError, zipfile.BadZipFile,
            ValueError, KeyError, AttributeError, TypeError, IndexError, OSError,
            UnicodeDecodeError, ImportError) as e:
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        if isinstance(e, EOFError) or any(w in reason for w in ("Ran out of input", "EOF",
                                                                 "truncated")):
            reason = f"it ends too early, truncated? ({reason})"
        raise CheckpointError(f"{path}: cannot be read ({reason}); {expected}") from None


def _strip_prefix(state: Mapping[str, torch.Tensor]) -> Dict[str, torch.Tensor]:
    if state and all(k.startswith("module.") for k in state):
        return {k[len("module."):]: v for k, v in state.items()}
    return dict(state)


def _is_state_dict(obj: Any) -> bool:
    return isinstance(obj, Mapping) and bool(obj) and all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in obj.items())


def _build(path: str, state: Dict[str, torch.Tensor], config: Dict[str, Any]) -> gnm_model.GNM:
    try:
        model = gnm_model.GNM(**config)
    except (TypeError, ValueError) as e:
        raise CheckpointError(f"{path}: model config {config} is not a GNM ({e})") from None
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as e:
        first = str(e).strip().splitlines()
        detail = " ".join(line.strip() for line in first[:3])
        raise CheckpointError(f"{path}: weights do not fit gnm_tools.model.GNM(**{config}) "
                              f"with strict=True: {detail[:400]}") from None
    return model.eval()


def _to_float(value: Any) -> Optional[float]:
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def load_checkpoint(path: str) -> LoadedCheckpoint:
    """Load any supported checkpoint; raise CheckpointError (one line) if it is unusable."""
    obj = _read(path)
    if isinstance(obj, Mapping) and obj.get("format") == PROJECT_FORMAT:
        return _load_project(path, obj)
    if isinstance(obj, Mapping) and "model" in obj:
        return _load_official(path, obj)
    if isinstance(obj, nn.Module):                  # torch.save(model) of a whole module
        return _load_official(path, {"model": obj})
    if _is_state_dict(obj):
        state = _strip_prefix(obj)
        return _from_state_dict(path, state, "state_dict")
    if isinstance(obj, Mapping):
        for key in ("state_dict", "model_state"):
            if _is_state_dict(obj.get(key)):
                return _from_state_dict(path, _strip_prefix(obj[key]), "state_dict")
        keys = ", ".join(sorted(str(k) for k in obj)[:12])
        raise CheckpointError(f"{path}: a dict with keys [{keys}]; expected an official GNM "
                              f"checkpoint (key 'model') or format '{PROJECT_FORMAT}'")
    raise CheckpointError(f"{path}: holds a {type(obj).__name__}; expected a dict with 'model' "
                          f"(official GNM checkpoint) or format '{PROJECT_FORMAT}'")


def _from_state_dict(path: str, state: Dict[str, torch.Tensor], fmt: str,
                     attrs: Optional[Dict[str, Any]] = None) -> LoadedCheckpoint:
    try:
        config = gnm_model.infer_config(state)
    except ValueError as e:
        raise CheckpointError(f"{path}: {e}") from None
    attrs = attrs or {}
    if attrs.get("learn_angle") is False:
        config["learn_angle"] = False
        total = state["action_predictor.0.weight"].shape[0]
        config["len_traj_pred"] = int(total // 2)
    for attr, key in (("context_size", "context_size"), ("len_trajectory_pred", "len_traj_pred"),
                      ("obs_encoding_size", "obs_encoding_size"),
                      ("goal_encoding_size", "goal_encoding_size")):
        if attr in attrs and attrs[attr] is not None and attrs[attr] != config[key]:
            raise CheckpointError(f"{path}: the pickled model says {attr}={attrs[attr]} but its "
                                  f"tensors say {key}={config[key]}")
    model = _build(path, state, config)
    return LoadedCheckpoint(model=model, config=config, source_format=fmt)


def _load_official(path: str, ckpt: Mapping) -> LoadedCheckpoint:
    module = ckpt["model"]
    data_parallel = False
    attrs: Dict[str, Any] = {}
    source_class = None
    if isinstance(module, nn.Module):
        if isinstance(module, nn.DataParallel) or (
                hasattr(module, "module") and isinstance(getattr(module, "module"), nn.Module)):
            data_parallel = True
            module = module.module
        source_class = getattr(type(module), "stand_in_for", None) or (
            f"{type(module).__module__}.{type(module).__qualname__}")
        for attr in ("context_size", "len_trajectory_pred", "learn_angle", "obs_encoding_size",
                     "goal_encoding_size"):
            if attr in module.__dict__:
                attrs[attr] = module.__dict__[attr]
        state = _strip_prefix(module.state_dict())
    elif _is_state_dict(module):
        state = _strip_prefix(module)
    else:
        raise CheckpointError(f"{path}: 'model' holds a {type(module).__name__}; expected the "
                              "pickled GNM module or its state dict")
    official = (source_class or "").split(".")[0] in AUTHOR_MODULE_PREFIXES
    loaded = _from_state_dict(path, state, "official" if official else "pickled-module", attrs)
    loaded.source_class = source_class
    loaded.data_parallel = data_parallel
    epoch = ckpt.get("epoch")
    loaded.epoch = int(epoch) if isinstance(epoch, (int, float)) else None
    loss = {k: _to_float(ckpt[k]) for k in ("avg_eval_loss", "avg_total_test_loss")
            if k in ckpt and _to_float(ckpt[k]) is not None}
    loaded.loss = loss or None
    if RemappingUnpickler.placeholders:
        loaded.notes.append("ignored (not needed for the weights): "
                            + ", ".join(sorted(RemappingUnpickler.placeholders)))
    optimizer = ckpt.get("optimizer")
    loaded.training = {"optimizer": type(optimizer).__name__} if optimizer is not None else {}
    return loaded


def _load_project(path: str, ckpt: Mapping) -> LoadedCheckpoint:
    version = ckpt.get("format_version")
    if version != PROJECT_FORMAT_VERSION:
        raise CheckpointError(f"{path}: {PROJECT_FORMAT} format_version {version!r}; this "
                              f"reader supports {PROJECT_FORMAT_VERSION}")
    if ckpt.get("architecture", "gnm") != "gnm":
        raise CheckpointError(f"{path}: architecture {ckpt.get('architecture')!r}, expected gnm")
    config = ckpt.get("config")
    state = ckpt.get("model_state")
    if not isinstance(config, Mapping) or not _is_state_dict(state):
        raise CheckpointError(f"{path}: {PROJECT_FORMAT} checkpoint needs a 'config' dict and "
                              "a 'model_state' state dict")
    config = dict(config)
    model = _build(path, _strip_prefix(state), config)
    training = dict(ckpt.get("training") or {})
    epoch = training.get("epoch")
    loss = {k: float(v) for k, v in training.items()
            if "loss" in k and _to_float(v) is not None}
    return LoadedCheckpoint(model=model, config=model.config(), source_format=PROJECT_FORMAT,
                            source_class="gnm_tools.model.GNM",
                            epoch=int(epoch) if isinstance(epoch, (int, float)) else None,
                            loss=loss or None, data=dict(ckpt.get("data") or {}),
                            training=training)


def save_project_checkpoint(path: str, model: gnm_model.GNM, *, image_size=(85, 64),
                            preprocess: str = "crop_4_3_bicubic",
                            data: Optional[Dict[str, Any]] = None,
                            training: Optional[Dict[str, Any]] = None,
                            optimizer: Optional[torch.optim.Optimizer] = None,
                            resume_state: Optional[Dict[str, Any]] = None) -> None:
    """Write this project's checkpoint format (see the module docstring), atomically.

    resume_state: what train.py --resume needs besides the optimizer (RNG states, gradient
    scaler, log window, launch settings); kept apart from ``training`` so that bundles, which
    copy ``training``, stay plain. The file is written to PATH.tmpPID, flushed to disk and
    renamed over PATH: a process killed at any moment leaves the previous checkpoint or the
    new one, never a torn file.
    """
    record = {
        "format": PROJECT_FORMAT,
        "format_version": PROJECT_FORMAT_VERSION,
        "architecture": "gnm",
        "config": model.config(),
        "model_state": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        "data": {"image_size": [int(image_size[0]), int(image_size[1])],
                 "preprocess": preprocess, **(data or {})},
        "training": dict(training or {}),
    }
    if optimizer is not None:
        record["optimizer"] = type(optimizer).__name__
        record["optimizer_state"] = optimizer.state_dict()
    if resume_state is not None:
        record["resume_state"] = resume_state
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "wb") as f:
            torch.save(record, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    try:        # the rename itself survives a power cut once the directory is synced
        fd = os.open(os.path.dirname(os.path.abspath(path)), os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError:
        pass

