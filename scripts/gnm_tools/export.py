"""A GNM checkpoint -> a model bundle: the two ONNX graphs, the OpenCV parity check, the YAML.

main(argv) is export_gnm.py's command; scripts/export_gnm.py's docstring describes the bundle
(files, graph rules for OpenCV 4.6, every YAML key). OpenCV runs the graphs through
opencv_bundle.OpenCVBundle, as the C++ runtime does.
"""

import argparse
import datetime
import hashlib
import io
import os
import sys
import tempfile
import warnings
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from gnm_tools import checkpoint as gnm_checkpoint
from gnm_tools import model as gnm_model
from gnm_tools import opencv_bundle
from gnm_tools import preprocess as gnm_preprocess
from gnm_tools.opencv_bundle import OpenCVBundle

OPSET = 10
DEFAULT_TOLERANCE = 1e-4
PARITY_BATCH = 20
ALLOWED_OPS = {"Conv", "Clip", "Add", "GlobalAveragePool", "Flatten", "Gemm", "Relu", "Concat"}
OBS_INPUTS, OBS_OUTPUTS = opencv_bundle.OBS_INPUTS, opencv_bundle.OBS_OUTPUTS
GOAL_INPUTS, GOAL_OUTPUTS = opencv_bundle.GOAL_INPUTS, opencv_bundle.GOAL_OUTPUTS
FRAME_ORDER = ("obs_img: context frames oldest first, current frame last; goal_img: the same "
               "frames followed by the goal image; 3 channels (RGB) per frame")
PREPROCESS_NOTES = {
    "drive-any-robot": "drive-any-robot deployment resizes bilinearly without a crop",
    "visualnav-transformer": "visualnav-transformer training crops to 4:3 and resizes with "
                             "Pillow bicubic",
    "default": "visualnav-transformer training preprocessing (4:3 crop, Pillow bicubic)",
}


class ParityError(Exception):
    """OpenCV disagrees with PyTorch: exit 1."""


# ----------------------------------------------------------------------------------------------
# ONNX graphs

def _wrappers(model: gnm_model.GNM):
    import torch

    class ObsEncoder(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.model = model

        def forward(self, obs_img):
            return self.model.encode_observation(obs_img)

    class GoalPredictor(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.model = model

        def forward(self, goal_img, obs_encoding_in):
            return self.model.predict_from_encoding(obs_encoding_in, goal_img)

    return ObsEncoder().eval(), GoalPredictor().eval()


def strip_initializer_identities(onnx_model) -> int:
    """Drop Identity nodes whose input is an initializer; consumers read the initializer."""
    graph = onnx_model.graph
    inits = {i.name for i in graph.initializer}
    outputs = {o.name for o in graph.output}
    rename, keep = {}, []
    for node in graph.node:
        if (node.op_type == "Identity" and node.input[0] in inits
                and node.output[0] not in outputs):
            rename[node.output[0]] = node.input[0]
        else:
            keep.append(node)
    for node in keep:
        for i, name in enumerate(node.input):
            while name in rename:
                name = rename[name]
            node.input[i] = name
    del graph.node[:]
    graph.node.extend(keep)
    return len(rename)


def export_graph(module, args: Tuple, input_names: List[str], output_names: List[str]) -> bytes:
    """torch.onnx.export at opset 10, static batch 1, cleaned and checked; returns the bytes."""
    import onnx
    import torch

    buf = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore")
        torch.onnx.export(module, args, buf, opset_version=OPSET, input_names=input_names,
                          output_names=output_names, do_constant_folding=True,
                          training=torch.onnx.TrainingMode.EVAL)
    proto = onnx.load_from_string(buf.getvalue())
    strip_initializer_identities(proto)
    onnx.checker.check_model(proto)
    ops = {n.op_type for n in proto.graph.node}
    if not ops <= ALLOWED_OPS:
        raise RuntimeError(f"exported graph uses {sorted(ops - ALLOWED_OPS)}, which OpenCV 4.6 "
                           f"is not trusted with; allowed: {sorted(ALLOWED_OPS)}")
    if [o.version for o in proto.opset_import if o.domain in ("", "ai.onnx")] != [OPSET]:
        raise RuntimeError(f"exported opset is not {OPSET}")
    return proto.SerializeToString()


# ----------------------------------------------------------------------------------------------
# parity

def parity_check(model: gnm_model.GNM, cvb: OpenCVBundle, image_size: Sequence[int],
                 seed: int = 0) -> Dict[str, float]:
    """Max abs differences OpenCV vs PyTorch (model.forward, post-processed) over the cases:
    batch 1, batch PARITY_BATCH, and one observation shared by PARITY_BATCH goals."""
    import torch
    w, h = int(image_size[0]), int(image_size[1])
    rng = np.random.default_rng(seed)
    k = model.context_size
    errors = {"obs_encoding": 0.0, "dist": 0.0, "waypoints": 0.0, "batched_vs_single": 0.0}

    def check(obs: np.ndarray, goal_frames: np.ndarray, shared: bool) -> Tuple[np.ndarray, ...]:
        n = goal_frames.shape[0]
        obs_batch = np.repeat(obs, n, axis=0) if shared else obs
        with torch.no_grad():
            t_enc = model.encode_observation(torch.from_numpy(obs)).numpy()
            t_dist, t_way = model(torch.from_numpy(obs_batch), torch.from_numpy(goal_frames))
        c_enc = cvb.encode(obs)
        goal_img = np.concatenate([obs_batch, goal_frames], axis=1)
        c_dist, _, c_way = cvb.predict(c_enc, goal_img)
        errors["obs_encoding"] = max(errors["obs_encoding"], float(np.abs(c_enc - t_enc).max()))
        errors["dist"] = max(errors["dist"], float(np.abs(c_dist - t_dist.numpy()).max()))
        errors["waypoints"] = max(errors["waypoints"],
                                  float(np.abs(c_way - t_way.numpy()).max()))
        for arr in (c_enc, c_dist, c_way):
            if not np.all(np.isfinite(arr)):
                raise ParityError("OpenCV produced non-finite outputs")
        return c_dist, c_way

    # batch 1, then a batch of 20 different observations and goals
    frames = gnm_preprocess.random_frames
    check(frames(rng, 1, k + 1, h, w), frames(rng, 1, 1, h, w), shared=False)
    obs20 = frames(rng, PARITY_BATCH, k + 1, h, w)
    goals20 = frames(rng, PARITY_BATCH, 1, h, w)
    check(obs20, goals20, shared=False)
    # one observation, 20 goals (the localisation query), and the same one goal at a time
    obs1 = obs20[:1]
    b_dist, b_way = check(obs1, goals20, shared=True)
    enc = cvb.encode(obs1)
    for i in range(3):
        goal_img = np.concatenate([obs1, goals20[i:i + 1]], axis=1)
        s_dist, _, s_way = cvb.predict(enc, goal_img)
        errors["batched_vs_single"] = max(errors["batched_vs_single"],
                                          float(np.abs(s_dist - b_dist[i:i + 1]).max()),
                                          float(np.abs(s_way - b_way[i:i + 1]).max()))
    return errors


# ----------------------------------------------------------------------------------------------
# bundle

def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


YAML_HEADER = """\
# GNM model bundle, written by scripts/export_gnm.py (key reference: its docstring).
# format_version: bundle layout version. architecture: gnm (conditioned GNM).
# onnx: the two OpenCV-DNN graphs; shapes use -1 for the batch (any N >= 1; the graphs
#   declare 1 and OpenCV reshapes on setInput). obs_encoder runs once per observation,
#   goal_predictor on N (observation + goal) stacks with obs_encoding_in repeated N times.
# context_size k: frames besides the current one; len_traj_pred: waypoints per prediction.
# image_size: [width, height]; channels_order; normalisation: (pixel / 255 - mean) / std.
# preprocess: crop_4_3_bicubic | resize_bilinear (algorithms: scripts/gnm_tools/preprocess.py).
# graph_does_cumsum / graph_normalises_angle false: the runtime reshapes action_raw to
#   [len_traj_pred, 4], running-sums x, y and divides (cos, sin) by max(norm, eps).
# waypoints_normalised: x, y in units of the training spacing; times max_v / frame_rate = m.
# training: what is known about the source; export: parity with PyTorch and tool versions.
"""


def build_metadata(name: str, loaded: gnm_checkpoint.LoadedCheckpoint, args, image_size,
                   preprocess: str, preprocess_note: str, obs_onnx: bytes, goal_onnx: bytes,
                   errors: Dict[str, float]) -> Dict:
    import cv2
    import torch
    model, cfg = loaded.model, loaded.config
    w, h = image_size
    k, length, enc = cfg["context_size"], cfg["len_traj_pred"], cfg["obs_encoding_size"]
    base = os.path.basename(name)
    training = {
        "source_checkpoint": os.path.basename(args.checkpoint),
        "source_sha256": sha256_file(args.checkpoint),
        "source_format": loaded.source_format,
    }
    if loaded.source_class:
        training["source_class"] = loaded.source_class
    if loaded.source_format == "official":
        training["data_parallel"] = loaded.data_parallel
    if loaded.epoch is not None:
        training["epoch"] = loaded.epoch
    for key, value in (loaded.loss or {}).items():
        training[key] = value
    for key, value in loaded.training.items():
        if key not in training and isinstance(value, (str, int, float, bool, list, dict)):
            training[key] = value
    data = dict(loaded.data)
    data.pop("image_size", None)
    data.pop("preprocess", None)
    for key, value in data.items():
        if key == "metric_waypoint_spacing" and isinstance(value, dict):
            key = "metric_waypoint_spacing_per_dataset"   # the runtime reads a number here
        training.setdefault(key, value)
    if args.metric_waypoint_spacing is not None:
        training["metric_waypoint_spacing"] = args.metric_waypoint_spacing
    if args.data_mixture:
        training["data_mixture"] = args.data_mixture
    normalised = bool(data.get("waypoints_normalised", True))
    return {
        "format_version": 1,
        "architecture": "gnm",
        "onnx": {
            "obs_encoder": {
                "file": f"{base}.obs.onnx",
                "sha256": sha256_bytes(obs_onnx),
                "inputs": {"obs_img": [-1, 3 * (k + 1), h, w]},
                "outputs": {"obs_encoding": [-1, enc]},
            },
            "goal_predictor": {
                "file": f"{base}.goal.onnx",
                "sha256": sha256_bytes(goal_onnx),
                "inputs": {"goal_img": [-1, 3 * (k + 2), h, w], "obs_encoding_in": [-1, enc]},
                "outputs": {"dist": [-1, 1], "action_raw": [-1, length * 4]},
            },
        },
        "context_size": k,
        "len_traj_pred": length,
        "learn_angle": True,
        "image_size": [w, h],
        "channels_order": "RGB",
        "normalisation": {"mean": list(gnm_preprocess.IMAGENET_MEAN),
                          "std": list(gnm_preprocess.IMAGENET_STD)},
        "preprocess": preprocess,
        "preprocess_note": preprocess_note,
        "frame_order": FRAME_ORDER,
        "obs_encoding_size": enc,
        "graph_does_cumsum": False,
        "graph_normalises_angle": False,
        "angle_normalise_eps": gnm_model.NORMALIZE_EPS,
        "waypoints_normalised": normalised,
        "parameters": gnm_model.count_trainable_parameters(model),
        "width": cfg["width"],
        "last_channel": cfg["last_channel"],
        "goal_encoding_size": cfg["goal_encoding_size"],
        "goal_hidden_size": cfg["goal_hidden_size"],
        "training": training,
        "export": {
            "max_abs_error": {key: float(f"{v:.3g}") for key, v in errors.items()},
            "tolerance": args.tolerance,
            "batch_sizes_checked": [1, PARITY_BATCH],
            "opencv_version": str(cv2.__version__),
            "torch_version": str(torch.__version__),
            "opset": OPSET,
            "exporter": "scripts/export_gnm.py",
            "created": datetime.datetime.now(datetime.timezone.utc).strftime(
                "%Y-%m-%dT%H:%M:%SZ"),
        },
    }


def dump_yaml(data: Dict) -> str:
    """Block-style mappings, flow-style lists of scalars (shapes, mean/std) on one line."""
    import yaml

    class Dumper(yaml.SafeDumper):
        pass

    def represent_list(dumper, value):
        flow = all(not isinstance(v, (list, dict)) for v in value)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=flow)

    Dumper.add_representer(list, represent_list)
    return yaml.dump(data, Dumper=Dumper, sort_keys=False, default_flow_style=False, width=100)


def write_bundle(name: str, meta: Dict, obs_onnx: bytes, goal_onnx: bytes) -> List[str]:
    """Write NAME.obs.onnx, NAME.goal.onnx, then NAME.yaml, each via a temp file + rename."""
    directory = os.path.dirname(os.path.abspath(name))
    os.makedirs(directory, exist_ok=True)
    targets = [(f"{name}.obs.onnx", obs_onnx), (f"{name}.goal.onnx", goal_onnx),
               (f"{name}.yaml", (YAML_HEADER + dump_yaml(meta)).encode())]
    umask = os.umask(0)
    os.umask(umask)
    temps = []
    try:
        for path, data in targets:
            fd, tmp = tempfile.mkstemp(dir=directory, prefix=".export_gnm.")
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.chmod(tmp, 0o666 & ~umask)
            temps.append((tmp, path))
        for tmp, path in temps:
            os.replace(tmp, path)
    finally:
        for tmp, _ in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return [path for path, _ in targets]


# ----------------------------------------------------------------------------------------------
# command line

def choose_preprocess(requested: str, loaded: gnm_checkpoint.LoadedCheckpoint
                      ) -> Tuple[str, str]:
    if requested != "auto":
        return gnm_preprocess.canonical_preprocess(requested), "chosen with --preprocess"
    recorded = loaded.data.get("preprocess")
    if recorded:
        return gnm_preprocess.canonical_preprocess(recorded), "recorded in the checkpoint"
    source = loaded.source_class or ""
    if source.startswith("gnm_train."):
        return gnm_preprocess.RESIZE_BILINEAR, PREPROCESS_NOTES["drive-any-robot"]
    if source.startswith("vint_train."):
        return gnm_preprocess.CROP_4_3_BICUBIC, PREPROCESS_NOTES["visualnav-transformer"]
    return gnm_preprocess.CROP_4_3_BICUBIC, PREPROCESS_NOTES["default"]


def bundle_name(out: str) -> str:
    for suffix in (".yaml", ".onnx"):
        if out.endswith(suffix):
            return out[: -len(suffix)]
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        description="Convert a GNM checkpoint (official or this project's) into an OpenCV "
                    "DNN model bundle: NAME.yaml, NAME.obs.onnx, NAME.goal.onnx.")
    p.add_argument("checkpoint", help="official .pth (gnm_large.pth, ...) or a project checkpoint")
    p.add_argument("--out", required=True, help="bundle path prefix NAME")
    p.add_argument("--image-size", type=gnm_preprocess.parse_image_size, default=None,
                   help="WIDTHxHEIGHT of the network input (default: the checkpoint's, or 85x64)")
    p.add_argument("--preprocess", default="auto",
                   choices=["auto"] + sorted(gnm_preprocess.PREPROCESS_ALIASES),
                   help="auto: the checkpoint's record; drive-any-robot checkpoints "
                        "resize_bilinear; otherwise crop_4_3_bicubic")
    p.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE,
                   help="max abs error OpenCV vs PyTorch (default 1e-4)")
    p.add_argument("--metric-waypoint-spacing", type=float, default=None,
                   help="metres per normalised waypoint unit in training (recorded)")
    p.add_argument("--data-mixture", default=None, help="training data description (recorded)")
    p.add_argument("--threads", type=int, default=2, help="OpenCV / torch threads (default 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random parity inputs")
    args = p.parse_args(argv)

    import torch
    torch.set_num_threads(max(1, args.threads))
    name = bundle_name(args.out)
    try:
        loaded = gnm_checkpoint.load_checkpoint(args.checkpoint)
    except gnm_checkpoint.CheckpointError as e:
        print(f"export_gnm: error: {e}", file=sys.stderr)
        return 2
    if not loaded.config["learn_angle"]:
        print(f"export_gnm: error: {args.checkpoint}: learn_angle is false; bundles expect "
              "(x, y, cos, sin) waypoints", file=sys.stderr)
        return 2
    image_size = args.image_size or tuple(loaded.data.get("image_size") or (85, 64))
    recorded = loaded.data.get("image_size")
    if recorded and tuple(recorded) != tuple(image_size):
        print(f"export_gnm: warning: the checkpoint was trained at {recorded[0]}x{recorded[1]}, "
              f"exporting at {image_size[0]}x{image_size[1]}", file=sys.stderr)
    preprocess, note = choose_preprocess(args.preprocess, loaded)
    model, cfg = loaded.model, loaded.config
    print(f"loaded {args.checkpoint}: {loaded.source_format}"
          f"{' (' + loaded.source_class + ')' if loaded.source_class else ''}"
          f"{', DataParallel' if loaded.data_parallel else ''}; context {cfg['context_size']}, "
          f"horizon {cfg['len_traj_pred']}, width {cfg['width']}, last conv "
          f"{cfg['last_channel']}, encodings {cfg['obs_encoding_size']}/"
          f"{cfg['goal_encoding_size']}, {gnm_model.count_trainable_parameters(model):,} "
          f"parameters")
    for line in loaded.notes:
        print(f"note: {line}")

    w, h = image_size
    k = cfg["context_size"]
    obs_mod, goal_mod = _wrappers(model)
    try:
        obs_onnx = export_graph(obs_mod, (torch.zeros(1, 3 * (k + 1), h, w),),
                                OBS_INPUTS, OBS_OUTPUTS)
        goal_onnx = export_graph(goal_mod, (torch.zeros(1, 3 * (k + 2), h, w),
                                            torch.zeros(1, cfg["obs_encoding_size"])),
                                 GOAL_INPUTS, GOAL_OUTPUTS)
    except RuntimeError as e:
        print(f"export_gnm: error: ONNX export failed: {e}", file=sys.stderr)
        return 1
    try:
        cvb = OpenCVBundle(obs_onnx, goal_onnx, cfg["len_traj_pred"], args.threads)
    except Exception as e:  # cv2.error has no importable base class of its own
        print(f"export_gnm: error: OpenCV cannot import the exported graph: "
              f"{str(e).strip().splitlines()[-1]}", file=sys.stderr)
        return 1
    try:
        errors = parity_check(model, cvb, image_size, seed=args.seed)
    except ParityError as e:
        print(f"export_gnm: error: {e}; nothing written", file=sys.stderr)
        return 1
    worst = max(errors.values())
    print("OpenCV vs PyTorch max abs error: " + ", ".join(
        f"{key} {value:.2e}" for key, value in errors.items())
        + f" (batches 1 and {PARITY_BATCH}, shared observation)")
    if not worst <= args.tolerance:
        print(f"export_gnm: error: max abs error {worst:.3g} exceeds the tolerance "
              f"{args.tolerance:g}; nothing written (float32 rounding grows with the size of "
              f"a network's activations: judge the figures above, then --tolerance)",
              file=sys.stderr)
        return 1
    meta = build_metadata(name, loaded, args, image_size, preprocess, note, obs_onnx,
                          goal_onnx, errors)
    try:
        written = write_bundle(name, meta, obs_onnx, goal_onnx)
    except OSError as e:
        print(f"export_gnm: error: cannot write the bundle {name}: {e}", file=sys.stderr)
        return 2
    print(f"preprocess: {preprocess} ({note})")
    print("wrote " + ", ".join(written))
    return 0
