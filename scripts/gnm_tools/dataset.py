"""GNM training data in the authors' dataset format: loading, validation and caching (sampling
batches from it: gnm_tools.sampling; the check/synth command line: gnm_tools.dataset_cli).

Layout (the format of the GNM / ViNT public datasets, and what ``gnm dataset collect`` writes):

    DATA/data_config.yaml                     per-dataset settings (below)
    DATA/<dataset>/<trajectory>/0.jpg, 1.jpg, ..., T-1.jpg, traj_data.pkl
    DATA/splits/<dataset>/train/traj_names.txt one trajectory folder name a line
    DATA/splits/<dataset>/test/traj_names.txt
    DATA/<dataset>/<trajectory>/view/0.jpg, ...  optional: the same poses seen from another
                                               camera mount (``gnm dataset collect
                                               --second-view``), for cross-mount distance pairs

``traj_data.pkl`` is a pickled dict {"position": float array [T, 2] (world x, y in metres),
"yaw": float array [T] (radians)}, one entry per frame, frames sampled at the dataset's frame
rate (4 Hz in the authors' data). NumPy arrays are expected (plain lists are accepted too).

data_config.yaml (a superset of the authors' data_config.yaml, whose top level maps dataset
names to {metric_waypoint_spacing: ...}; that flat form is read too):

    format: gnm-dataset              # optional
    format_version: 1                # optional
    datasets:
      <dataset>:
        metric_waypoint_spacing: 0.17  # required: mean metres between consecutive samples
        frame_rate: 4.0                # optional, Hz of the samples (default 4)
        waypoint_spacing: 1            # optional int: samples between context frames, between
                                       #   waypoints and per distance unit (default 1)
        end_slack: 0                   # optional int: final samples never used as observations
        data_folder: <dataset>         # optional, relative to the yaml (default <dataset>)
        split_folder: splits/<dataset> # optional, relative to the yaml (default splits/<dataset>)
        train: data_splits/<dataset>/train  # optional: the folder of one split's traj_names.txt
        test: data_splits/<dataset>/test    #   (the authors' training-config keys), relative or
                                            #   absolute; wins over split_folder for that split
        weight: 1.0                    # optional: relative sampling weight (see below)
        available: true                # optional: false leaves the dataset out (authors' key)
        ...                            # anything else (robot, camera, worlds) is recorded as is

The authors' two files both read as they are: their per-dataset data_config.yaml (flat, names
at the top level, metric_waypoint_spacing each) and the ``datasets:`` section of their training
config (data_folder, train, test, end_slack, ...; metric_waypoint_spacing, where missing, is the
authors' published value for their seven dataset names, AUTHORS_SPACING, with a note on stderr).

Mixing datasets: one data_config may name datasets anywhere on disk (data_folder and the split
folders are paths relative to the yaml, or absolute), e.g. real processed datasets next to
simulated ones, each with a ``weight``. train.py draws dataset d with a share proportional to
weight_d * n_d ** a, n_d its observations and a = 1 / 0.5 / 0 for --dataset-balance
proportional / sqrt / equal (with all weights 1 and proportional: a plain shuffle, the authors'
concatenation).

Sampling (the authors' recipe): an observation is the current frame plus context_size earlier
frames (oldest first, waypoint_spacing apart). A positive goal lies 0..max_dist (20) samples
ahead in the same trajectory, distance label = offset; a negative goal is a frame of another
trajectory (of the same dataset when it has several), label max_dist. Action labels are the
next len_traj_pred (5) poses in the current frame's ego frame (x forward, y left):
(x, y, cos dyaw, sin dyaw), x and y divided by metric_waypoint_spacing * waypoint_spacing
(normalised, one unit = one sample's mean travel) unless ``normalised=False``. The action loss
applies to positives 2..10 ahead only (action_mask).

Speed: every frame of a split is decoded and preprocessed once (OpenCV decode, as the C++
runtime; the bundle's 4:3 centre crop + Pillow bicubic resize) into one uint8 [N, H, W, 3]
array held in RAM and cached on disk (.npy keyed by dataset, split, image size, preprocess and
the trajectories' files), so a training step only gathers rows: ~10 ms at batch 64.

Bad data (missing image, malformed pickle, too-short trajectory, missing or empty split) raises
DataError naming the file with ``on_bad_data="stop"``; with ``"skip"`` the trajectory (or the
dataset's split) is left out with a one-line warning on stderr.

Command line (main; scripts/gnm_dataset.py): ``gnm_dataset.py check DATA`` validates and
summarises a dataset (exit 2 on bad data); ``gnm_dataset.py synth OUT`` writes a small synthetic
dataset in this format (a reference for writers of the format, and the toy data of the pipeline
test).
"""

import concurrent.futures
import hashlib
import json
import math
import os
import pickle
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from gnm_tools import preprocess as gnm_preprocess

CONFIG_FILE = "data_config.yaml"
SPLITS_DIR = "splits"
TRAJ_NAMES = "traj_names.txt"
TRAJ_DATA = "traj_data.pkl"
VIEW_DIR = "view"
MAX_DIST = 20                    # distance labels 0..20; negatives are labelled 20
ACTION_RANGE = (2, 10)           # action loss on positives this many samples ahead (inclusive)
CLOSE_MAX = 10                   # pairwise accuracy: a close goal is <= 10 ahead ...
FAR_MIN = 13                     # ... a far goal > 12 ahead
DEFAULT_FRAME_RATE = 4.0
EVAL_MIN_HISTORY = 5             # eval observations need 5 past frames whatever the model's k
CACHE_VERSION = 1
BAD_DATA_CHOICES = ("skip", "stop")


class DataError(ValueError):
    """Bad or missing training data; the message is one line naming the file."""


def warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr, flush=True)


# ----------------------------------------------------------------------------------------------
# data_config.yaml

# metric_waypoint_spacing of the authors' processed datasets (GNM_FACTS.md), by their names
AUTHORS_SPACING = {"recon": 0.25, "scand": 0.38, "tartan_drive": 0.72, "go_stanford": 0.12,
                   "cory_hall": 0.06, "seattle": 0.35, "sacson": 0.255}


@dataclass
class DatasetSpec:
    """One dataset (one robot / embodiment in collected data) and where its files are."""

    name: str
    data_folder: str
    split_folder: str
    metric_waypoint_spacing: float
    frame_rate: float = DEFAULT_FRAME_RATE
    waypoint_spacing: int = 1
    end_slack: int = 0
    config_file: str = ""
    extra: Dict[str, Any] = field(default_factory=dict)
    weight: float = 1.0
    split_paths: Dict[str, str] = field(default_factory=dict)   # split -> traj_names folder

    def record(self) -> Dict[str, Any]:
        """Plain-data description for checkpoints and logs."""
        out = {"metric_waypoint_spacing": self.metric_waypoint_spacing,
               "frame_rate": self.frame_rate, "waypoint_spacing": self.waypoint_spacing,
               "end_slack": self.end_slack, "weight": self.weight,
               "data_folder": self.data_folder}
        for key, value in self.extra.items():
            if isinstance(value, (str, int, float, bool, list, dict)) or value is None:
                out.setdefault(key, value)
        return out


_SPEC_KEYS = {"metric_waypoint_spacing", "frame_rate", "waypoint_spacing", "end_slack",
              "data_folder", "split_folder", "weight", "train", "test", "available"}


def _number(path: str, where: str, value: Any, kind: type, minimum: float,
            strict: bool = False) -> Any:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if ok and kind is int:
        ok = float(value).is_integer()
    if ok:
        value = kind(value)
        ok = math.isfinite(value) and (value > minimum if strict else value >= minimum)
    if not ok:
        rel = ">" if strict else ">="
        raise DataError(f"{path}: {where} must be {'an integer' if kind is int else 'a number'} "
                        f"{rel} {minimum}, got {value!r}")
    return value


def load_data_config(path: str, only: Optional[Sequence[str]] = None) -> List[DatasetSpec]:
    """Read a data_config.yaml (or a DATA folder holding one) into DatasetSpecs.

    ``only`` selects datasets by name (an unknown name is an error).
    """
    import yaml
    if os.path.isdir(path):
        path = os.path.join(path, CONFIG_FILE)
    if not os.path.isfile(path):
        raise DataError(f"{path}: no such file (expected a data_config.yaml with "
                        "metric_waypoint_spacing per dataset)")
    try:
        with open(path, "r", encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise DataError(f"{path}: not valid YAML ({first})") from None
    if not isinstance(doc, dict):
        raise DataError(f"{path}: expected a mapping of dataset names (or 'datasets:')")
    if "format_version" in doc and doc["format_version"] != 1:
        raise DataError(f"{path}: format_version {doc['format_version']!r}, expected 1")
    if "datasets" in doc:
        entries = doc["datasets"]
        if not isinstance(entries, dict) or not entries:
            raise DataError(f"{path}: 'datasets' must map dataset names to settings")
    else:   # the authors' flat form: dataset names at the top level (other keys ignored)
        entries = {k: v for k, v in doc.items()
                   if isinstance(v, dict) and "metric_waypoint_spacing" in v}
        if not entries:
            raise DataError(f"{path}: no dataset found (expected 'datasets:' or top-level "
                            "dataset names with metric_waypoint_spacing)")
    root = os.path.dirname(os.path.abspath(path))
    specs = []
    for name, entry in entries.items():
        name = str(name)
        if not isinstance(entry, dict):
            raise DataError(f"{path}: datasets.{name} must be a mapping")
        if entry.get("available", True) is False:
            warn(f"{path}: datasets.{name} has available: false; left out")
            continue
        if "metric_waypoint_spacing" not in entry:
            if name not in AUTHORS_SPACING:
                raise DataError(f"{path}: datasets.{name}.metric_waypoint_spacing is missing "
                                "(mean metres between consecutive samples)")
            entry = {**entry, "metric_waypoint_spacing": AUTHORS_SPACING[name]}
            warn(f"{path}: datasets.{name}: metric_waypoint_spacing {AUTHORS_SPACING[name]} "
                 "(the authors' value for this dataset; set it in the file to change it)")
        where = f"datasets.{name}"
        spacing = _number(path, f"{where}.metric_waypoint_spacing",
                          entry["metric_waypoint_spacing"], float, 0.0, strict=True)
        weight = _number(path, f"{where}.weight", entry.get("weight", 1.0), float, 0.0, True)
        split_paths = {}
        for split_key in ("train", "test"):
            if split_key in entry:
                if not isinstance(entry[split_key], str) or not entry[split_key].strip():
                    raise DataError(f"{path}: {where}.{split_key} must be the path of the "
                                    "folder holding that split's traj_names.txt")
                split_paths[split_key] = os.path.join(root, entry[split_key].strip())
        frame_rate = _number(path, f"{where}.frame_rate",
                             entry.get("frame_rate", DEFAULT_FRAME_RATE), float, 0.0, True)
        wp_spacing = _number(path, f"{where}.waypoint_spacing",
                             entry.get("waypoint_spacing", 1), int, 1)
        end_slack = _number(path, f"{where}.end_slack", entry.get("end_slack", 0), int, 0)
        data_folder = os.path.join(root, str(entry.get("data_folder", name)))
        split_folder = os.path.join(root, str(entry.get("split_folder",
                                                        os.path.join(SPLITS_DIR, name))))
        extra = {k: v for k, v in entry.items() if k not in _SPEC_KEYS}
        specs.append(DatasetSpec(name, data_folder, split_folder, spacing, frame_rate,
                                 wp_spacing, end_slack, path, extra, weight, split_paths))
    if not specs:
        raise DataError(f"{path}: every dataset is marked available: false")
    if only:
        specs = _named(specs, only, lambda missing, known: f"{path}: no dataset named "
                       f"{missing} (it has {known})")
    return specs


def _named(specs: List[DatasetSpec], only: Sequence[str], message) -> List[DatasetSpec]:
    """The specs named in ``only``, in its order; DataError(message(missing, known)) if some
    are not there (both comma-separated names)."""
    known = {s.name: s for s in specs}
    missing = [n for n in only if n not in known]
    if missing:
        raise DataError(message(", ".join(missing), ", ".join(sorted(known))))
    return [known[n] for n in only]


def load_specs(sources: Sequence[str], only: Optional[Sequence[str]] = None
               ) -> List[DatasetSpec]:
    """DatasetSpecs from several data_config files / DATA folders; names must be unique."""
    specs: List[DatasetSpec] = []
    for src in sources:
        specs += load_data_config(src)
    seen: Dict[str, str] = {}
    for s in specs:
        if s.name in seen:
            raise DataError(f"{s.config_file}: dataset '{s.name}' is also defined in "
                            f"{seen[s.name]}; dataset names must be unique")
        seen[s.name] = s.config_file
    if only:
        specs = _named(specs, only, lambda missing, known: f"no dataset named {missing} in "
                       f"{', '.join(sources)} (known: {known})")
    return specs


# ----------------------------------------------------------------------------------------------
# traj_data.pkl

class _TrajUnpickler(pickle.Unpickler):
    """Only NumPy arrays, scalars and plain containers: a pickle is data, never code."""

    _NUMPY = {("numpy.core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
              ("numpy", "ndarray"), ("numpy", "dtype"), ("numpy.core.numeric", "_frombuffer")}
    _BUILTINS = {"list", "dict", "tuple", "float", "int", "complex", "bytes", "bytearray"}

    def find_class(self, module: str, name: str):
        if module.startswith("numpy._core"):          # pickles written by NumPy 2
            module = "numpy.core" + module[len("numpy._core"):]
        if (module, name) in self._NUMPY:
            return super().find_class(module, name)
        if module in ("builtins", "__builtin__") and name in self._BUILTINS:
            return super().find_class(module, name)
        if (module, name) in (("collections", "OrderedDict"), ("_codecs", "encode"),
                              ("copyreg", "_reconstructor")):
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"refusing global {module}.{name}")


def read_traj_data(path: str) -> Tuple[np.ndarray, np.ndarray]:
    """(position float64 [T, 2], yaw float64 [T]) from a traj_data.pkl; DataError if malformed."""
    if not os.path.isfile(path):
        raise DataError(f"{path}: missing (expected a pickled dict with 'position' [T, 2] and "
                        "'yaw' [T])")
    try:
        with open(path, "rb") as f:
            obj = _TrajUnpickler(f, encoding="latin1").load()
    except Exception as e:  # pickle raises many types on garbage input
        detail = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise DataError(f"{path}: malformed pickle ({detail}); expected a dict with "
                        "'position' [T, 2] and 'yaw' [T]") from None
    if not isinstance(obj, dict) or "position" not in obj or "yaw" not in obj:
        what = f"keys {sorted(map(str, obj))}" if isinstance(obj, dict) else type(obj).__name__
        raise DataError(f"{path}: holds {what}; expected a dict with 'position' and 'yaw'")
    try:
        pos = np.asarray(obj["position"], dtype=np.float64)
        yaw = np.asarray(obj["yaw"], dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise DataError(f"{path}: 'position' / 'yaw' are not numeric arrays ({e})") from None
    if yaw.ndim == 2 and yaw.shape[1] == 1:
        yaw = yaw[:, 0]
    if pos.ndim != 2 or pos.shape[1] < 2:
        raise DataError(f"{path}: 'position' has shape {list(pos.shape)}, expected [T, 2]")
    pos = pos[:, :2]
    if yaw.ndim != 1 or yaw.shape[0] != pos.shape[0]:
        raise DataError(f"{path}: 'yaw' has shape {list(yaw.shape)}, expected [{pos.shape[0]}] "
                        "(one per position)")
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(yaw))):
        raise DataError(f"{path}: 'position' / 'yaw' contain NaN or infinite values")
    return np.ascontiguousarray(pos), np.ascontiguousarray(yaw)


def write_traj_data(path: str, position: np.ndarray, yaw: np.ndarray) -> None:
    """Write a traj_data.pkl exactly as the authors' processing scripts do (float64 arrays)."""
    record = {"position": np.asarray(position, np.float64).reshape(-1, 2),
              "yaw": np.asarray(yaw, np.float64).reshape(-1)}
    with open(path, "wb") as f:
        pickle.dump(record, f, protocol=2)


def minimal_traj_pickle(position: np.ndarray, yaw: np.ndarray) -> bytes:
    r"""traj_data.pkl bytes as a writer without Python can emit them (the C++ collector).

    Pickle protocol 3, no memo; pickle.load gives {"position": float64 [T, 2], "yaw":
    float64 [T]}, C order, little-endian: exactly what np.ndarray pickles to. Layout:

      80 03 } (                                  PROTO 3, EMPTY_DICT, MARK
        X <u32 8> "position" ARRAY(T, 2)          BINUNICODE key, value
        X <u32 3> "yaw"      ARRAY(T)
      u .                                         SETITEMS, STOP
      ARRAY(shape) =
        c "numpy.core.multiarray\n_reconstruct\n"  c "numpy\nndarray\n"
        K 00 85  C 01 "b"  87 R                   _reconstruct(ndarray, (0,), b"b")
        ( K 01  SHAPE                              state: version 1, shape,
          c "numpy\ndtype\n" X <u32 2> "f8" 89 88 87 R        dtype("f8", False, True)
          ( K 03 X <u32 1> "<" N N N J ff ff ff ff J ff ff ff ff K 00 t b   its state
          89  B <u32 8 * size> <float64 data>      not Fortran order, raw bytes
        t b                                        TUPLE, BUILD
      SHAPE = J <i32 T> K 02 86 for [T, 2];  J <i32 T> 85 for [T]
    (u32 / i32 little-endian; letters are the opcode bytes of the same ASCII character.)
    """
    import struct

    def u32(n: int) -> bytes:
        return struct.pack("<I", n)

    def array(a: np.ndarray) -> bytes:
        a = np.ascontiguousarray(a, dtype="<f8")
        shape = b"J" + struct.pack("<i", a.shape[0]) + (b"K\x02\x86" if a.ndim == 2 else b"\x85")
        data = a.tobytes()
        return (b"cnumpy.core.multiarray\n_reconstruct\ncnumpy\nndarray\n" b"K\x00\x85C\x01b\x87R"
                b"(K\x01" + shape + b"cnumpy\ndtype\nX" + u32(2) + b"f8\x89\x88\x87R"
                b"(K\x03X" + u32(1) + b"<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb"
                b"\x89B" + u32(len(data)) + data + b"tb")

    pos = np.asarray(position, np.float64).reshape(-1, 2)
    yaw = np.asarray(yaw, np.float64).reshape(-1)
    return (b"\x80\x03}(X" + u32(8) + b"position" + array(pos) + b"X" + u32(3) + b"yaw"
            + array(yaw) + b"u.")


# ----------------------------------------------------------------------------------------------
# splits and frames

def read_split(spec: DatasetSpec, split: str) -> List[str]:
    """Trajectory names of <split_folder>/<split>/traj_names.txt (blank lines ignored), or of
    the split's own folder where the config names one (``train:`` / ``test:``)."""
    path = os.path.join(split_folder_of(spec, split), TRAJ_NAMES)
    if not os.path.isfile(path):
        raise DataError(f"{path}: missing (the '{split}' split of dataset {spec.name}: one "
                        "trajectory folder name a line)")
    with open(path, "r", encoding="utf-8") as f:
        names = [line.strip() for line in f if line.strip()]
    if not names:
        raise DataError(f"{path}: empty split (no trajectory names)")
    return names


def split_folder_of(spec: DatasetSpec, split: str) -> str:
    return spec.split_paths.get(split) or os.path.join(spec.split_folder, split)


def check_folders(specs: Sequence[DatasetSpec], splits: Sequence[str]) -> None:
    """DataError naming the first missing dataset folder or split file (nothing is decoded):
    bad input found before any training starts."""
    for spec in specs:
        if not os.path.isdir(spec.data_folder):
            raise DataError(f"{spec.config_file}: dataset {spec.name}: data folder "
                            f"{spec.data_folder} does not exist")
        for split in splits:
            read_split(spec, split)


def preprocess_uint8(rgb: np.ndarray, image_size: Tuple[int, int], method: str) -> np.ndarray:
    """uint8 RGB [h, w, 3] -> uint8 RGB [H, W, 3] at image_size = (W, H), before normalisation.

    crop_4_3_bicubic is exact (the bundle's preprocessing up to the float conversion);
    resize_bilinear is computed in float and rounded to uint8 (within 0.5 / 255 of the runtime).
    """
    out_w, out_h = int(image_size[0]), int(image_size[1])
    method = gnm_preprocess.canonical_preprocess(method)
    if method == gnm_preprocess.CROP_4_3_BICUBIC:
        from PIL import Image
        h, w = rgb.shape[:2]
        crop = np.ascontiguousarray(gnm_preprocess.center_crop(
            rgb, *gnm_preprocess.crop_box_4_3(w, h)))
        if crop.shape[1] == out_w and crop.shape[0] == out_h:
            return crop
        return np.asarray(Image.fromarray(crop, "RGB").resize((out_w, out_h), Image.BICUBIC))
    chw = rgb.transpose(2, 0, 1).astype(np.float32) / np.float32(255)
    out = gnm_preprocess.bilinear_resize_chw(chw, out_w, out_h)
    return np.clip(np.rint(out * 255), 0, 255).astype(np.uint8).transpose(1, 2, 0)


@dataclass
class Trajectory:
    dataset: int          # index into SplitData.specs
    name: str
    folder: str
    start: int            # row of frame 0 in SplitData.frames
    length: int
    view_start: int = -1  # row of frame 0's second view (view/0.jpg), -1 without one


@dataclass
class SplitData:
    """All frames of one split of one or more datasets, decoded once."""

    specs: List[DatasetSpec]
    split: str
    image_size: Tuple[int, int]
    preprocess: str
    frames: np.ndarray                  # uint8 [N, H, W, 3]
    position: np.ndarray                # float64 [N, 2], world metres
    yaw: np.ndarray                     # float64 [N]
    frame_dataset: np.ndarray           # int32 [N]
    trajectories: List[Trajectory]
    skipped: List[str] = field(default_factory=list)

    @property
    def num_frames(self) -> int:
        return int(self.frames.shape[0])

    def describe(self) -> str:
        parts = []
        for i, s in enumerate(self.specs):
            trajs = [t for t in self.trajectories if t.dataset == i]
            frames = sum(t.length for t in trajs)
            views = sum(1 for t in trajs if t.view_start >= 0)
            parts.append(f"{s.name} ({len(trajs)} trajectories, {frames} frames, "
                         f"{s.metric_waypoint_spacing:g} m/sample"
                         f"{f', {views} with a second view' if views else ''})")
        return "; ".join(parts)


def has_view(folder: str) -> bool:
    return os.path.isdir(os.path.join(folder, VIEW_DIR))


def _traj_signature(folder: str, length: int) -> List:
    """Cheap change detector: folder and pickle mtimes / sizes, number of frames."""
    st = os.stat(folder)
    pk = os.stat(os.path.join(folder, TRAJ_DATA))
    sig = [int(st.st_mtime_ns), int(pk.st_mtime_ns), int(pk.st_size), int(length)]
    return sig + ["view"] if has_view(folder) else sig   # (keys without views are unchanged)


def _decode_trajectory(folder: str, length: int, image_size: Tuple[int, int],
                       method: str) -> np.ndarray:
    """[length, H, W, 3] frames, followed by as many of view/ when the trajectory has them."""
    views = has_view(folder)
    out = np.empty((length * (2 if views else 1), image_size[1], image_size[0], 3), np.uint8)
    for j in range(len(out)):
        i = j % length
        path = os.path.join(folder, VIEW_DIR, f"{i}.jpg") if j >= length else \
            os.path.join(folder, f"{i}.jpg")
        if not os.path.isfile(path):
            raise DataError(f"{path}: missing image (traj_data.pkl has {length} poses, so "
                            f"0.jpg .. {length - 1}.jpg are expected"
                            f"{' here and in ' + VIEW_DIR + '/' if views else ''})")
        try:
            rgb = gnm_preprocess.load_image_rgb(path)
        except gnm_preprocess.ImageError as e:
            raise DataError(str(e)) from None
        out[j] = preprocess_uint8(rgb, image_size, method)
    return out


def min_trajectory_length(context_size: int, len_traj_pred: int, spec: DatasetSpec) -> int:
    """Fewest samples a trajectory needs to yield one observation with its action labels."""
    return (context_size + len_traj_pred) * spec.waypoint_spacing + 1 + spec.end_slack


def _bad(policy: str, message: str, skipped: List[str]) -> None:
    if policy == "stop":
        raise DataError(message)
    warn(f"{message} (skipped)")
    skipped.append(message)


def load_split(specs: Sequence[DatasetSpec], split: str, image_size: Tuple[int, int] = (85, 64),
               preprocess: str = gnm_preprocess.CROP_4_3_BICUBIC, on_bad_data: str = "stop",
               min_length: Optional[int] = None, cache_dir: Optional[str] = "auto",
               threads: int = 2, quiet: bool = False, shared: bool = False) -> SplitData:
    """Load (decode or read from cache) every frame of ``split`` of each dataset.

    min_length: trajectories shorter than this many samples count as bad ("too short");
    default min_trajectory_length(5, 5, spec). cache_dir: "auto" puts the cache in
    <folder of data_config.yaml>/.gnm_cache, None disables it.
    shared: the frames are a read-only memory map of a cache file (the dataset's own, or for
    several datasets one file of them all in <cache>/shared/), so that the processes of a
    data-parallel run on one machine share one copy in the page cache instead of each holding
    its own; without a cache, a private array as usual.
    """
    if on_bad_data not in BAD_DATA_CHOICES:
        raise ValueError(f"on_bad_data must be one of {BAD_DATA_CHOICES}")
    preprocess = gnm_preprocess.canonical_preprocess(preprocess)
    image_size = (int(image_size[0]), int(image_size[1]))
    skipped: List[str] = []
    kept_specs: List[DatasetSpec] = []
    cache_files: List[Optional[str]] = []
    chunks, positions, yaws, owners = [], [], [], []
    trajectories: List[Trajectory] = []
    row = 0
    t0 = time.time()
    for spec in specs:
        try:
            names = read_split(spec, split)
        except DataError as e:
            _bad(on_bad_data, str(e), skipped)
            continue
        if not os.path.isdir(spec.data_folder):
            _bad(on_bad_data, f"{spec.data_folder}: missing dataset folder of {spec.name}",
                 skipped)
            continue
        need = min_length if min_length is not None else min_trajectory_length(5, 5, spec)
        good: List[Tuple[str, str, np.ndarray, np.ndarray]] = []
        for name in names:
            folder = os.path.join(spec.data_folder, name)
            if not os.path.isdir(folder):
                _bad(on_bad_data, f"{folder}: missing trajectory folder (listed in "
                     f"{os.path.join(split_folder_of(spec, split), TRAJ_NAMES)})", skipped)
                continue
            try:
                pos, yaw = read_traj_data(os.path.join(folder, TRAJ_DATA))
            except DataError as e:
                _bad(on_bad_data, str(e), skipped)
                continue
            if len(pos) < need:
                _bad(on_bad_data, f"{os.path.join(folder, TRAJ_DATA)}: trajectory too short "
                     f"({len(pos)} samples, need >= {need})", skipped)
                continue
            good.append((name, folder, pos, yaw))
        frames, cached = _load_frames(spec, split, good, image_size, preprocess, on_bad_data,
                                      skipped, cache_dir, threads, quiet, mmap=shared)
        if not frames:
            _bad(on_bad_data, f"{os.path.join(split_folder_of(spec, split), TRAJ_NAMES)}: no "
                 f"usable trajectory in the '{split}' split of {spec.name}", skipped)
            continue
        ds_index = len(kept_specs)
        kept_specs.append(spec)
        cache_files.append(cached)
        for (name, folder, pos, yaw), arr in frames:
            copies = len(arr) // len(pos)     # 2 where the frames have a second view
            trajectories.append(Trajectory(ds_index, name, folder, row, len(pos),
                                           row + len(pos) if copies == 2 else -1))
            chunks.append(arr)
            positions.append(np.concatenate([pos] * copies))
            yaws.append(np.concatenate([yaw] * copies))
            owners.append(np.full(len(arr), ds_index, np.int32))
            row += len(arr)
    if not trajectories:
        raise DataError(f"no usable trajectory in the '{split}' split of "
                        f"{', '.join(s.name for s in specs)}")
    frames = None
    if shared and cache_files and all(cache_files):
        frames = _shared_frames(cache_files, split, chunks, row)
    if frames is None:
        frames = np.concatenate(chunks) if len(chunks) > 1 else chunks[0]
    data = SplitData(kept_specs, split, image_size, preprocess, frames,
                     np.concatenate(positions), np.concatenate(yaws), np.concatenate(owners),
                     trajectories, skipped)
    if not quiet:
        print(f"{split}: {data.describe()} [{time.time() - t0:.1f} s]", flush=True)
    return data


def _cache_path(spec: DatasetSpec, split: str, image_size, preprocess: str, good,
                cache_dir: Optional[str]) -> Optional[str]:
    if cache_dir is None:
        return None
    if cache_dir == "auto":
        cache_dir = os.path.join(os.path.dirname(spec.config_file) or ".", ".gnm_cache")
    key = {"version": CACHE_VERSION, "data_folder": os.path.abspath(spec.data_folder),
           "split": split, "image_size": list(image_size), "preprocess": preprocess,
           "trajectories": [[name, _traj_signature(folder, len(pos))]
                            for name, folder, pos, _ in good]}
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    return os.path.join(cache_dir, f"{spec.name}.{split}.{image_size[0]}x{image_size[1]}."
                                   f"{preprocess}.{digest}.npy")


def _shared_frames(cache_files: List[str], split: str, chunks, rows: int
                   ) -> Optional[np.ndarray]:
    """A read-only memory map holding the split's frames in order (load_split shared=True):
    the one dataset's cache file itself, or one file of all the datasets' frames."""
    try:
        if len(cache_files) == 1:
            arr = np.load(cache_files[0], mmap_mode="r")
            return arr if len(arr) == rows else None
        names = "|".join(os.path.basename(f) for f in cache_files)
        digest = hashlib.sha256(f"{split}|{names}".encode()).hexdigest()[:16]
        directory = os.path.join(os.path.dirname(cache_files[0]), "shared")
        path = os.path.join(directory, f"{split}.{digest}.npy")
        if not os.path.isfile(path):
            os.makedirs(directory, exist_ok=True)
            tmp = f"{path}.tmp{os.getpid()}.npy"
            np.save(tmp, np.concatenate(chunks))
            os.replace(tmp, path)
            for old in os.listdir(directory):       # stale files of the same split
                if old.startswith(f"{split}.") and ".tmp" not in old and \
                        old != os.path.basename(path):
                    os.unlink(os.path.join(directory, old))
        arr = np.load(path, mmap_mode="r")
        return arr if len(arr) == rows else None
    except (OSError, ValueError) as e:
        warn(f"frames not shared between processes (each holds its own copy): {e}")
        return None


def _load_frames(spec, split, good, image_size, preprocess, on_bad_data, skipped, cache_dir,
                 threads, quiet, mmap: bool = False):
    """([(trajectory tuple, uint8 frames)] for the good trajectories, from cache or decoded;
    the cache file holding exactly those frames in that order, or None)."""
    if not good:
        return [], None
    path = _cache_path(spec, split, image_size, preprocess, good, cache_dir)
    if path and os.path.isfile(path):
        try:
            arr = np.load(path, mmap_mode="r" if mmap else None)
            lengths = [len(g[2]) * (2 if has_view(g[1]) else 1) for g in good]
            if arr.shape == (sum(lengths), image_size[1], image_size[0], 3):
                out, row = [], 0
                for g, n in zip(good, lengths):
                    out.append((g, arr[row:row + n]))
                    row += n
                return out, path
        except (OSError, ValueError):
            pass
        warn(f"{path}: unreadable frame cache, decoding again")
    t0 = time.time()
    out: List = []
    with concurrent.futures.ThreadPoolExecutor(max(1, threads)) as pool:
        futures = [pool.submit(_decode_trajectory, folder, len(pos), image_size, preprocess)
                   for _, folder, pos, _ in good]
        for g, fut in zip(good, futures):
            try:
                out.append((g, fut.result()))
            except DataError as e:
                if on_bad_data == "stop":
                    for other in futures:
                        other.cancel()
                _bad(on_bad_data, str(e), skipped)
    if not quiet:
        n = sum(len(a) for _, a in out)
        print(f"decoded {n} frames of {spec.name}/{split} in {time.time() - t0:.1f} s",
              flush=True)
    # cache only a complete decode: a skipped trajectory would change the key next time anyway
    cached = None
    if path and out and len(out) == len(good):
        try:
            directory = os.path.dirname(path)
            os.makedirs(directory, exist_ok=True)
            tmp = f"{path}.tmp{os.getpid()}.npy"
            np.save(tmp, np.concatenate([a for _, a in out]))
            os.replace(tmp, path)
            cached = path
            stem = os.path.basename(path).rsplit(".", 2)[0] + "."
            for old in os.listdir(directory):     # stale caches of the same split and size
                if old.startswith(stem) and old.endswith(".npy") and ".tmp" not in old \
                        and old != os.path.basename(path):
                    os.unlink(os.path.join(directory, old))
        except OSError as e:
            warn(f"cannot write the frame cache {path}: {e}")
    return out, cached


# ----------------------------------------------------------------------------------------------
# a synthetic dataset in the exact format (toy data for tests, and a reference for writers)

def _texture(rng: np.random.Generator, width: int, height: int) -> np.ndarray:
    """A wide smooth random panorama (uint8 [height, width, 3]) with stripes and blobs."""
    x = np.arange(width)[None, :, None].astype(np.float64)
    y = np.arange(height)[:, None, None].astype(np.float64)
    img = np.zeros((height, width, 3))
    for _ in range(6):
        fx, fy = rng.uniform(0.01, 0.12), rng.uniform(0.0, 0.1)
        phase = rng.uniform(0, 2 * np.pi, 3)
        img += rng.uniform(20, 50) * np.sin(fx * x + fy * y + phase)
    for _ in range(max(4, width // 40)):
        cx, cy, r = rng.uniform(0, width), rng.uniform(0, height), rng.uniform(5, 20)
        img[((x[..., 0] - cx) ** 2 + (y[..., 0] - cy) ** 2) < r * r] += rng.uniform(-90, 90, 3)
    return np.clip(128 + img, 0, 255).astype(np.uint8)


def write_synthetic_dataset(out: str, datasets: int = 2, trajectories: int = 6,
                            length: int = 40, image_size: Tuple[int, int] = (160, 120),
                            seed: int = 0) -> str:
    """Write OUT/data_config.yaml, OUT/<ds>/<traj>/{i.jpg, traj_data.pkl}, OUT/splits/.

    Each trajectory slides a camera window along its own random panorama while the robot
    drives forward and turns, and the window zooms in as it advances (a crude "looming"), so
    temporal distance and motion can be learned from the pixels. Returns the config path.
    """
    import cv2
    import yaml
    rng = np.random.default_rng(seed)
    w, h = image_size
    config: Dict[str, Any] = {"format": "gnm-dataset", "format_version": 1, "datasets": {}}
    for d in range(datasets):
        name = f"synth_robot{d}"
        spacing = 0.1 + 0.1 * d
        config["datasets"][name] = {"metric_waypoint_spacing": spacing, "frame_rate": 4.0,
                                    "robot": f"synthetic robot {d}"}
        names = []
        for j in range(trajectories):
            traj = f"world{j % 3}_traj{j}"
            names.append(traj)
            folder = os.path.join(out, name, traj)
            os.makedirs(folder, exist_ok=True)
            pano = _texture(rng, w * 4 + length * 8, h * 2)
            omega = rng.uniform(-0.25, 0.25)
            yaw = rng.uniform(-np.pi, np.pi) + np.cumsum(np.full(length, omega)
                                                         + rng.normal(0, 0.03, length))
            step = spacing * rng.uniform(0.8, 1.2)
            pos = np.cumsum(np.stack([np.cos(yaw), np.sin(yaw)], 1) * step, 0)
            pos += rng.uniform(-5, 5, 2)
            for i in range(length):
                zoom = 1.0 - 0.3 * i / length
                cw, ch = int(w * 2 * zoom), int(h * 2 * zoom)
                x0 = int(i * 6 - omega * i * 20) + w
                y0 = (h * 2 - ch) // 2
                crop = pano[y0:y0 + ch, x0:x0 + cw]
                frame = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)
                cv2.imwrite(os.path.join(folder, f"{i}.jpg"), frame[:, :, ::-1],
                            [cv2.IMWRITE_JPEG_QUALITY, 90])
            write_traj_data(os.path.join(folder, TRAJ_DATA), pos, yaw)
        n_test = max(1, trajectories // 3)
        for split, part in (("train", names[:-n_test]), ("test", names[-n_test:])):
            split_dir = os.path.join(out, SPLITS_DIR, name, split)
            os.makedirs(split_dir, exist_ok=True)
            with open(os.path.join(split_dir, TRAJ_NAMES), "w", encoding="utf-8") as f:
                f.write("".join(f"{n}\n" for n in part))
    path = os.path.join(out, CONFIG_FILE)
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(config, f, sort_keys=False)
    return path
