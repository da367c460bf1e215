#!/usr/bin/python3
"""Convert a GNM checkpoint into a model bundle that the C++ runtime loads with OpenCV DNN.

    export_gnm.py CHECKPOINT --out NAME [--image-size 85x64]
                  [--preprocess auto|crop_4_3_bicubic|resize_bilinear] [--tolerance 1e-4]
                  [--metric-waypoint-spacing M] [--data-mixture TEXT] [--threads 2]

CHECKPOINT is an official checkpoint (gnm_large.pth, ..., read without the authors' package) or
this project's own (see gnm_tools/checkpoint.py). NAME is a path prefix; the bundle is three
files:

    NAME.yaml        the metadata below (the runtime reads shapes and settings from here)
    NAME.obs.onnx    observation encoder: obs_img [N, 3(k+1), H, W] -> obs_encoding [N, E]
    NAME.goal.onnx   goal encoder + trunk + heads: goal_img [N, 3(k+2), H, W] (observation
                     channels followed by the goal image) and obs_encoding_in [N, E]
                     -> dist [N, 1], action_raw [N, len_traj_pred * 4]

Why two graphs: the distance query over a window of map nodes shares one observation embedding
across N goals, so the obs encoder must run once and the goal part N times. One ONNX file with
two disconnected parts imports into OpenCV 4.6, but its Net runs every layer on every forward
whichever output is asked for (measured: the obs-only forward costs as much as both parts), so
the parts are separate graphs.

Graph rules (OpenCV 4.6 pitfalls): opset 10 (opset 11's 3-input Clip, i.e. every ReLU6, is
rejected); batch declared 1 in the graph -- OpenCV reshapes to any N on setInput (dynamic batch
dims make its importer fail at the trunk's Concat); no CumSum / ReduceL2 (they import and then
answer wrongly): the graph ends at the raw action head and the runtime does, per goal,
    a = action_raw reshaped [len_traj_pred, 4]; x, y: running sums over the steps;
    (cos, sin) /= max(sqrt(cos^2 + sin^2), 1e-12).
Identity nodes the exporter makes for de-duplicated initialisers (OpenCV rejects them) are
removed. Only Conv, Clip, Add, GlobalAveragePool, Flatten, Gemm, Relu and Concat may appear.

Before anything is written, OpenCV imports both graphs and its answers (post-processed as
above, in NumPy) are compared with the PyTorch model's forward on random images, at batch 1,
at batch 20 and with one observation shared by 20 goals; the run fails (exit 1, nothing
written) if the max abs error exceeds the tolerance. Bad input exits 2 with one line.

Bundle YAML keys (NAME.yaml; also described in its comment header):
  format_version          1
  architecture            gnm (the conditioned GNM of Shah et al.)
  onnx                    obs_encoder / goal_predictor: file (relative to the yaml), sha256,
                          inputs {name: shape}, outputs {name: shape}; -1 = batch (any N >= 1)
  context_size            k: past frames besides the current one (obs_img has 3(k+1) channels)
  len_traj_pred           number of waypoints
  learn_angle             true: each waypoint is (x, y, cos yaw, sin yaw)
  image_size              [width, height] of every frame fed to the network
  channels_order          RGB
  normalisation           mean, std per channel (ImageNet), applied to pixel / 255
  preprocess              crop_4_3_bicubic | resize_bilinear (gnm_tools/preprocess.py has the
                          exact algorithms); preprocess_note says why this one
  frame_order             how frames stack on channels (context oldest first, current, goal)
  obs_encoding_size       E, width of obs_encoding / obs_encoding_in
  graph_does_cumsum       false: the runtime sums x, y over the steps
  graph_normalises_angle  false: the runtime L2-normalises (cos, sin), eps angle_normalise_eps
  angle_normalise_eps     1e-12 (torch.nn.functional.normalize's default)
  waypoints_normalised    true: x, y are in units of metric_waypoint_spacing; multiply by
                          max_v / frame_rate of the robot to get metres
  parameters              trainable parameter count of the PyTorch model
  width, last_channel, goal_encoding_size, goal_hidden_size   the rest of the architecture
  training                what is known: source_checkpoint, source_sha256, source_format,
                          source_class, data_parallel, epoch, losses, data_mixture,
                          metric_waypoint_spacing (metres per unit, a number; a per-dataset
                          mapping goes to metric_waypoint_spacing_per_dataset), and a project
                          checkpoint's own records
  export                  max_abs_error {obs_encoding, dist, waypoints}, tolerance,
                          batch_sizes_checked, opencv_version, torch_version, opset, exporter,
                          created (UTC)
"""

import sys

from gnm_tools.export import main

if __name__ == "__main__":
    sys.exit(main())
