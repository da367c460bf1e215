# GNM model bundle, written by scripts/export_gnm.py (key reference: its docstring).
# format_version: bundle layout version. architecture: gnm (conditioned GNM).
# onnx: the two OpenCV-DNN graphs; shapes use -1 for the batch (any N >= 1; the graphs
#   declare 1 and OpenCV reshapes on setInput). obs_encoder runs once per observation,
#   goal_predictor on N (observation + goal) stacks with obs_encoding_in repeated N times.
# context_size k: frames besides the current one; len_traj_pred: waypoints per prediction.
# image_size: [width, height]; channels_order; normalisation: (pixel / 255 - mean) / std.
# preprocess: crop_4_3_bicubic | resize_bilinear (exact algorithms: scripts/gnm_preprocess.py).
# graph_does_cumsum / graph_normalises_angle false: the runtime reshapes action_raw to
#   [len_traj_pred, 4], running-sums x, y and divides (cos, sin) by max(norm, eps).
# waypoints_normalised: x, y in units of the training spacing; times max_v / frame_rate = m.
# training: what is known about the source; export: parity with PyTorch and tool versions.
format_version: 1
architecture: gnm
onnx:
  obs_encoder:
    file: gnm_sim.obs.onnx
    sha256: 9020a47b933ea64ee1058eb81f54e384d8a47dc49a01f3ed449e202173c8180e
    inputs:
      obs_img: [-1, 18, 64, 85]
    outputs:
      obs_encoding: [-1, 512]
  goal_predictor:
    file: gnm_sim.goal.onnx
    sha256: 905501dd83303965b7e7f5a544dfeada6a46c9970d9dc02f7ae27db6540dddf9
    inputs:
      goal_img: [-1, 21, 64, 85]
      obs_encoding_in: [-1, 512]
    outputs:
      dist: [-1, 1]
      action_raw: [-1, 20]
context_size: 5
len_traj_pred: 5
learn_angle: true
image_size: [85, 64]
channels_order: RGB
normalisation:
  mean: [0.485, 0.456, 0.406]
  std: [0.229, 0.224, 0.225]
preprocess: crop_4_3_bicubic
preprocess_note: recorded in the checkpoint
frame_order: 'obs_img: context frames oldest first, current frame last; goal_img: the same frames followed
  by the goal image; 3 channels (RGB) per frame'
obs_encoding_size: 512
graph_does_cumsum: false
graph_normalises_angle: false
angle_normalise_eps: 1.0e-12
waypoints_normalised: true
parameters: 2190565
width: 0.5
last_channel: 512
goal_encoding_size: 512
goal_hidden_size: 512
training:
  source_checkpoint: gnm.pth
  source_sha256: 26b85f827705a1bce470176563c80c488b94a26670d11537f6209bfa314d896f
  source_format: gnm-project
  source_class: gnm_model.GNM
  epoch: 5
  train_loss: 0.19964
  train_dist_loss: 23.71164
  train_action_loss: 0.16217
  step: 3410
  steps_per_epoch: 660
  elapsed_s: 3300.1
  elapsed_min: 55.0
  lr: 1.0e-05
  batch: 64
  seed: 1
  threads: 2
  alpha: 0.5
  augment: true
  flip: false
  turn_weight: 2.0
  negative_prob: 0.05
  dataset_balance: proportional
  lr_decay: cosine
  base_lr: 0.0005
  channels_last: true
  command: /work/main/scripts/train.py --data /work/data/sim5 --out-dir /work/data/run_main --time-budget-min
    55 --lr-decay cosine --augment --turn-weight 2 --threads 2 --seed 1
  git_commit: b52ca26
  torch_version: 1.13.0a0
  last_eval:
    test:
      observations: 200
      pairwise_acc: 0.9723
      pairwise_acc_far: 0.9561
      pairwise_acc_negative: 0.9884
      pairs_far: 17600
      pairs_negative: 4400
      spearman_per_obs: 0.904
      spearman_pooled: 0.8078
      dist_mae: 2.7052
      waypoint_pairs: 1800
      waypoint_cos_sim: 0.9971
      endpoint_error: 0.9241
      mean_waypoint_error: 0.5456
      heading_error_deg: 3.4424
      straight_endpoint_error: 0.8068
      straight_cos_sim: 0.9972
      turn_fraction: 0.055
      endpoint_error_turns: 2.3019
      straight_endpoint_error_turns: 2.213
      waypoint_cos_sim_turns: 0.9514
      endpoint_gain_vs_straight: -0.1454
      step: 3410
  datasets: [turtlebot2, vizbot, rc_car, jackal, spot]
  data_mixture: 5 simulated robots (turtlebot2, vizbot, rc_car, jackal, spot), 20 train worlds of 5 styles,
    240 trajectories, 44659 frames
  metric_waypoint_spacing: 0.100969
  metric_waypoint_spacing_per_dataset:
    turtlebot2: 0.09199743474862675
    vizbot: 0.05793450483981076
    rc_car: 0.20897073874396505
    jackal: 0.30243479863192246
    spot: 0.2238984190330407
  dataset_settings:
    turtlebot2:
      metric_waypoint_spacing: 0.09199743474862675
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      robot: /work/main/examples/robots/turtlebot2.yaml
      drive: differential
      max_v: 0.5
      camera:
        model: fisheye
        fov_deg: 180
        mount_height: 0.3
        width: 160
        height: 120
      trajectories:
        train: 59
        test: 15
      frames: 14781
    vizbot:
      metric_waypoint_spacing: 0.05793450483981076
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      robot: /work/main/examples/robots/vizbot.yaml
      drive: differential
      max_v: 0.3
      camera:
        model: fisheye
        fov_deg: 160
        mount_height: 0.25
        width: 160
        height: 120
      trajectories:
        train: 60
        test: 15
      frames: 30553
    rc_car:
      metric_waypoint_spacing: 0.20897073874396505
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      robot: /work/main/examples/robots/rc_car.yaml
      drive: ackermann
      max_v: 1.2
      camera:
        model: pinhole
        fov_deg: 90
        mount_height: 0.2
        width: 160
        height: 120
      trajectories:
        train: 42
        test: 11
      frames: 4067
    jackal:
      metric_waypoint_spacing: 0.30243479863192246
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      robot: /work/main/examples/robots/jackal.yaml
      drive: differential
      max_v: 2
      camera:
        model: fisheye
        fov_deg: 150
        mount_height: 0.35
        width: 160
        height: 120
      trajectories:
        train: 38
        test: 7
      frames: 2657
    spot:
      metric_waypoint_spacing: 0.2238984190330407
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      robot: /work/main/examples/robots/spot.yaml
      drive: holonomic
      max_v: 1.5
      camera:
        model: pinhole
        fov_deg: 90
        mount_height: 0.7
        width: 160
        height: 120
      trajectories:
        train: 41
        test: 10
      frames: 3784
  frame_rate: [4.0]
  waypoints_normalised: true
  train_split: train
  test_split: test
  train_trajectories: 240
  train_frames: 44659
  data_config: [/work/data/sim5]
export:
  max_abs_error:
    obs_encoding: 3.58e-06
    dist: 1.0e-05
    waypoints: 3.81e-06
    batched_vs_single: 0.0
  tolerance: 0.0001
  batch_sizes_checked: [1, 20]
  opencv_version: 4.6.0
  torch_version: 1.13.0a0
  opset: 10
  exporter: scripts/export_gnm.py
  created: '2026-12-12T21:38:15Z'
