"""A bundle's graphs in OpenCV DNN, run the way the C++ runtime runs them (NumPy + cv2 only).

obs_encoder:    obs_img [N, 3(k+1), H, W] -> obs_encoding [N, E]
goal_predictor: goal_img [N, 3(k+2), H, W], obs_encoding_in [N, E]
                -> dist [N, 1], action_raw [N, L*4]
The waypoints are post-processed here exactly as the C++ side must: reshape action_raw to
[N, L, 4]; x, y running sums over the L steps (float32, in step order); (cos, sin) divided by
max(sqrt(cos * cos + sin * sin), 1e-12) in float32.
"""

import os
from typing import Dict, Tuple

import numpy as np

OBS_INPUTS, OBS_OUTPUTS = ["obs_img"], ["obs_encoding"]
GOAL_INPUTS, GOAL_OUTPUTS = ["goal_img", "obs_encoding_in"], ["dist", "action_raw"]
NORMALIZE_EPS = 1e-12


def postprocess_numpy(action_raw: np.ndarray, len_traj_pred: int) -> np.ndarray:
    """[N, L*4] raw head -> [N, L, 4] waypoints in float32, as the C++ runtime computes them."""
    a = action_raw.reshape(action_raw.shape[0], len_traj_pred, 4).astype(np.float32)
    out = np.empty_like(a)
    out[:, :, 0:2] = np.cumsum(a[:, :, 0:2], axis=1, dtype=np.float32)
    norm = np.sqrt(a[:, :, 2] * a[:, :, 2] + a[:, :, 3] * a[:, :, 3]).astype(np.float32)
    norm = np.maximum(norm, np.float32(NORMALIZE_EPS))
    out[:, :, 2] = a[:, :, 2] / norm
    out[:, :, 3] = a[:, :, 3] / norm
    return out


class OpenCVBundle:
    """The two graphs in OpenCV DNN (CPU backend)."""

    def __init__(self, obs_onnx: bytes, goal_onnx: bytes, len_traj_pred: int,
                 threads: int = 2) -> None:
        import cv2
        cv2.setNumThreads(threads)
        self.obs_net = cv2.dnn.readNetFromONNX(np.frombuffer(obs_onnx, np.uint8))
        self.goal_net = cv2.dnn.readNetFromONNX(np.frombuffer(goal_onnx, np.uint8))
        for net in (self.obs_net, self.goal_net):
            net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
            net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
        self.len_traj_pred = len_traj_pred

    @classmethod
    def from_yaml(cls, bundle_path: str, threads: int = 2) -> Tuple["OpenCVBundle", Dict]:
        import yaml
        with open(bundle_path) as f:
            meta = yaml.safe_load(f)
        base = os.path.dirname(os.path.abspath(bundle_path))
        blobs = []
        for graph in ("obs_encoder", "goal_predictor"):
            with open(os.path.join(base, meta["onnx"][graph]["file"]), "rb") as f:
                blobs.append(f.read())
        return cls(blobs[0], blobs[1], int(meta["len_traj_pred"]), threads), meta

    def encode(self, obs_img: np.ndarray) -> np.ndarray:
        self.obs_net.setInput(np.ascontiguousarray(obs_img, np.float32), OBS_INPUTS[0])
        return self.obs_net.forward(OBS_OUTPUTS[0]).copy()

    def predict(self, obs_encoding: np.ndarray, goal_img: np.ndarray
                ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """obs_encoding [N or 1, E] (1 is repeated), goal_img [N, 3(k+2), H, W]
        -> dist [N, 1], action_raw [N, L*4], waypoints [N, L, 4]."""
        n = goal_img.shape[0]
        if obs_encoding.shape[0] == 1 and n > 1:
            obs_encoding = np.repeat(obs_encoding, n, axis=0)
        self.goal_net.setInput(np.ascontiguousarray(goal_img, np.float32), GOAL_INPUTS[0])
        self.goal_net.setInput(np.ascontiguousarray(obs_encoding, np.float32), GOAL_INPUTS[1])
        dist, raw = self.goal_net.forward(GOAL_OUTPUTS)
        raw = raw.reshape(n, -1).copy()
        return dist.reshape(n, 1).copy(), raw, postprocess_numpy(raw, self.len_traj_pred)
