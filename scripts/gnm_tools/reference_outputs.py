"""PyTorch reference answers on images for a bundle, for the C++ runtime's parity tests.

main(argv) is reference_outputs.py's command; the files it writes: its docstring.
"""

import argparse
import os
import sys
from typing import Dict, List, Optional, Sequence

import numpy as np

from gnm_tools import checkpoint as gnm_checkpoint
from gnm_tools import preprocess as gnm_preprocess

TOLERANCE = 1e-4


class InputError(Exception):
    """Bad input: exit 2 with this one-line message."""


def load_bundle(path: str) -> Dict:
    import yaml
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such bundle file (expected NAME.yaml from export_gnm.py)")
    try:
        with open(path) as f:
            meta = yaml.safe_load(f)
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(meta, dict) or meta.get("architecture") != "gnm":
        raise InputError(f"{path}: not a GNM bundle (expected architecture: gnm)")
    for key in ("format_version", "context_size", "len_traj_pred", "image_size", "preprocess",
                "obs_encoding_size", "onnx"):
        if key not in meta:
            raise InputError(f"{path}: bundle lacks '{key}'")
    if meta["format_version"] != 1:
        raise InputError(f"{path}: format_version {meta['format_version']}, expected 1")
    try:
        meta["preprocess"] = gnm_preprocess.canonical_preprocess(meta["preprocess"])
    except ValueError as e:
        raise InputError(f"{path}: {e}") from None
    return meta


def crop_record(rgb: np.ndarray, method: str) -> Dict:
    h, w = rgb.shape[:2]
    record = {"decoded_size": [int(w), int(h)]}
    if method != gnm_preprocess.CROP_4_3_BICUBIC:
        record["crop"] = None
        return record
    cw, ch = gnm_preprocess.crop_box_4_3(w, h)
    pad = [0, 0, 0, 0]
    if cw > w or ch > h:
        pad = [(cw - w) // 2 if cw > w else 0, (ch - h) // 2 if ch > h else 0,
               (cw - w + 1) // 2 if cw > w else 0, (ch - h + 1) // 2 if ch > h else 0]
        left = top = 0
    else:
        top, left = int(round((h - ch) / 2.0)), int(round((w - cw) / 2.0))
    record["crop"] = {"left": left, "top": top, "width": cw, "height": ch,
                      "pad_left_top_right_bottom": pad}
    return record


def write_f32(path: str, array: np.ndarray) -> Dict:
    arr = np.ascontiguousarray(array, dtype="<f4")
    arr.tofile(path)
    return {"file": os.path.basename(path), "dtype": "float32",
            "shape": [int(s) for s in arr.shape]}


def write_u8(path: str, array: np.ndarray) -> Dict:
    arr = np.ascontiguousarray(array, dtype=np.uint8)
    arr.tofile(path)
    return {"file": os.path.basename(path), "dtype": "uint8", "shape": [int(s) for s in arr.shape]}


def resized_u8(rgb: np.ndarray, image_size: Sequence[int]) -> np.ndarray:
    """The 4:3 crop resized by Pillow (uint8 RGB [H, W, 3]): the bicubic port's exact target."""
    from PIL import Image
    cw, ch = gnm_preprocess.crop_box_4_3(rgb.shape[1], rgb.shape[0])
    crop = np.ascontiguousarray(gnm_preprocess.center_crop(rgb, cw, ch))
    out = Image.fromarray(crop, "RGB").resize((int(image_size[0]), int(image_size[1])),
                                              Image.BICUBIC)
    return np.asarray(out)


def floats(values) -> List:
    """float32 values as Python floats (the double nearest is exact; repr round-trips)."""
    return np.asarray(values, np.float32).astype(np.float64).tolist()


def compute(args) -> Dict:
    import torch
    torch.set_num_threads(max(1, args.threads))
    meta = load_bundle(args.bundle)
    k, length = int(meta["context_size"]), int(meta["len_traj_pred"])
    image_size = [int(v) for v in meta["image_size"]]
    method = meta["preprocess"]
    if len(args.context) != k + 1:
        raise InputError(f"expected {k + 1} --context images (context_size {k} + the current "
                         f"frame, oldest first), got {len(args.context)}")
    try:
        loaded = gnm_checkpoint.load_checkpoint(args.checkpoint)
    except gnm_checkpoint.CheckpointError as e:
        raise InputError(str(e)) from None
    cfg = loaded.config
    for key in ("context_size", "len_traj_pred", "obs_encoding_size"):
        if cfg[key] != meta[key]:
            raise InputError(f"{args.checkpoint}: {key} {cfg[key]} but the bundle says "
                             f"{meta[key]}: not the checkpoint this bundle came from")
    model = loaded.model

    frames, resized, records, spec_err = [], [], [], 0.0
    for role, paths in (("context", args.context), ("goal", args.goal)):
        for i, path in enumerate(paths):
            try:
                rgb = gnm_preprocess.load_image_rgb(path)
            except gnm_preprocess.ImageError as e:
                raise InputError(str(e)) from None
            frame = gnm_preprocess.preprocess_frame(rgb, image_size, method)
            spec = gnm_preprocess.preprocess_frame_spec(rgb, image_size, method)
            spec_err = max(spec_err, float(np.abs(frame - spec).max()))
            frames.append((role, i, frame))
            if method == gnm_preprocess.CROP_4_3_BICUBIC:
                resized.append((role, i, resized_u8(rgb, image_size)))
            records.append({"role": role, "index": i, "image": path, **crop_record(rgb, method)})
    if spec_err > 1e-6:
        raise RuntimeError(f"NumPy preprocessing spec differs from Pillow/torch by {spec_err:g}")
    context = [f for role, _, f in frames if role == "context"]
    goals = [f for role, _, f in frames if role == "goal"]
    obs_img = gnm_preprocess.stack_frames(context)
    n = len(goals)
    goal_frames = np.stack(goals).astype(np.float32)
    goal_img = np.concatenate([np.repeat(obs_img, n, axis=0), goal_frames], axis=1)

    with torch.no_grad():
        obs_t = torch.from_numpy(obs_img)
        encoding = model.encode_observation(obs_t)
        dist, action_raw = model.predict_from_encoding(encoding.repeat(n, 1),
                                                       torch.from_numpy(goal_img))
        dist_fwd, waypoints = model(obs_t.repeat(n, 1, 1, 1), torch.from_numpy(goal_frames))
        single = [model(obs_t, torch.from_numpy(goal_frames[j:j + 1])) for j in range(n)]
    encoding, dist, action_raw = encoding.numpy(), dist.numpy(), action_raw.numpy()
    waypoints, dist_fwd = waypoints.numpy(), dist_fwd.numpy()
    batch_err = max(max(float(np.abs(d.numpy() - dist_fwd[j]).max()),
                        float(np.abs(w.numpy() - waypoints[j]).max()))
                    for j, (d, w) in enumerate(single))
    opencv_err = opencv_difference(args.bundle, obs_img, goal_img, dist_fwd, waypoints,
                                   encoding, args.threads)

    stem = os.path.splitext(os.path.abspath(args.out))[0]
    os.makedirs(os.path.dirname(stem), exist_ok=True)
    tensors = {}
    for role, i, frame in frames:
        tensors[f"{role}{i}"] = write_f32(f"{stem}.{role}{i}.f32", frame)
    for role, i, img in resized:
        tensors[f"{role}{i}_resized"] = write_u8(f"{stem}.{role}{i}.resized.u8", img)
    for key, arr in (("obs_img", obs_img), ("goal_img", goal_img), ("obs_encoding", encoding),
                     ("dist", dist_fwd), ("action_raw", action_raw), ("waypoints", waypoints)):
        tensors[key] = write_f32(f"{stem}.{key}.f32", arr)
    results = [{"goal": args.goal[j], "dist": floats(dist_fwd[j, 0]),
                "waypoints": floats(waypoints[j])} for j in range(n)]
    return {
        "bundle": os.path.relpath(os.path.abspath(args.bundle), os.path.dirname(stem)),
        "checkpoint": os.path.basename(args.checkpoint),
        "preprocess": method,
        "image_size": image_size,
        "context_size": k,
        "len_traj_pred": length,
        "tolerance": TOLERANCE,
        "images": records,
        "tensors": tensors,
        "results": results,
        "checks": {
            "spec_vs_pillow_torch_preprocess": spec_err,
            "torch_batched_vs_single": batch_err,
            "opencv_vs_torch": opencv_err,
        },
    }


def opencv_difference(bundle_path: str, obs_img, goal_img, dist, waypoints, encoding,
                      threads: int) -> Dict[str, float]:
    """Run the bundle's graphs in OpenCV on the same tensors; max abs difference from torch."""
    from gnm_tools import opencv_bundle
    try:
        cvb, _ = opencv_bundle.OpenCVBundle.from_yaml(bundle_path, threads)
    except (KeyError, TypeError, OSError) as e:
        raise InputError(f"{bundle_path}: cannot read its ONNX graphs ({e})") from None
    enc = cvb.encode(obs_img)
    c_dist, _, c_way = cvb.predict(enc, goal_img)
    return {"obs_encoding": float(np.abs(enc - encoding).max()),
            "dist": float(np.abs(c_dist - dist).max()),
            "waypoints": float(np.abs(c_way - waypoints).max())}


HEADER = """\
# Reference outputs for a GNM bundle, written by scripts/reference_outputs.py.
# tensors: raw little-endian files (C order) next to this file, with dtype and shape.
# results: per goal, distance and waypoints [x, y, cos, sin] after cumsum + normalisation.
# A C++ runtime given the same images must match these within `tolerance` (absolute).
"""


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(description="PyTorch reference distances, waypoints and "
                                "preprocessed tensors for a bundle (C++ parity fixtures).")
    p.add_argument("bundle", help="NAME.yaml written by export_gnm.py")
    p.add_argument("--checkpoint", required=True, help="the checkpoint the bundle came from")
    p.add_argument("--context", nargs="+", required=True,
                   help="context_size + 1 images, oldest first, current frame last")
    p.add_argument("--goal", nargs="+", required=True, help="one or more goal images")
    p.add_argument("--out", required=True, help="ref.yaml to write (tensors go beside it)")
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args(argv)
    try:
        record = compute(args)
    except InputError as e:
        print(f"reference_outputs: error: {e}", file=sys.stderr)
        return 2
    from gnm_tools import export
    with open(args.out, "w") as f:
        f.write(HEADER + export.dump_yaml(record))
    cv = record["checks"]["opencv_vs_torch"]
    print(f"wrote {args.out} ({len(record['results'])} goals, {len(record['tensors'])} tensors); "
          f"OpenCV vs torch max abs error: dist {cv['dist']:.2e}, waypoints "
          f"{cv['waypoints']:.2e}, obs_encoding {cv['obs_encoding']:.2e}")
    return 0
