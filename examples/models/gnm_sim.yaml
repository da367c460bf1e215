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
    sha256: 83c683e4128f024857a45177e659581d6cbf0bc6074ca8a1ff62bb74a8c31ca5
    inputs:
      obs_img: [-1, 18, 64, 85]
    outputs:
      obs_encoding: [-1, 512]
  goal_predictor:
    file: gnm_sim.goal.onnx
    sha256: 66f956d0e086ebe10c732d4f5308b46dd00937d53cc617c7b39e292c75995e80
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
  source_sha256: 9275baf082b49a2250349136e1415c22e91f10fea85d321bc4f8d71dce5aa27b
  source_format: gnm-project
  source_class: gnm_model.GNM
  epoch: 2
  train_loss: 0.25091
  train_dist_loss: 18.70683
  train_action_loss: 0.31475
  step: 3777
  steps_per_epoch: 1792
  elapsed_s: 3000.4
  elapsed_min: 50.01
  lr: 1.0e-05
  batch: 64
  seed: 2
  threads: 2
  alpha: 0.5
  augment: true
  flip: true
  turn_weight: 2.0
  negative_prob: 0.05
  dataset_balance: proportional
  lr_decay: cosine
  base_lr: 0.0005
  channels_last: true
  command: scripts/train.py --data /work/data/sim5 --data /work/data/sim6 --out-dir /work/data/run_v2
    --time-budget-min 50 --lr-decay cosine --augment --flip --turn-weight 2 --threads 2 --seed 2 --init-from
    examples/models/gnm_sim.pth
  git_commit: 549f3cb
  torch_version: 1.13.0a0
  init_from: /work/main/examples/models/gnm_sim.pth
  init_format: gnm-project
  last_eval:
    test:
      observations: 200
      pairwise_acc: 0.9615
      pairwise_acc_far: 0.9364
      pairwise_acc_negative: 0.9866
      pairs_far: 17600
      pairs_negative: 4400
      spearman_per_obs: 0.8668
      spearman_pooled: 0.7757
      dist_mae: 2.7586
      waypoint_pairs: 1800
      waypoint_cos_sim: 0.9742
      endpoint_error: 1.2884
      mean_waypoint_error: 0.7493
      heading_error_deg: 10.4744
      straight_endpoint_error: 1.6097
      straight_cos_sim: 0.9744
      turn_fraction: 0.18
      endpoint_error_turns: 2.2716
      straight_endpoint_error_turns: 2.6659
      waypoint_cos_sim_turns: 0.861
      endpoint_gain_vs_straight: 0.1996
      step: 3777
  datasets: [turtlebot2, vizbot, rc_car, jackal, spot, turtlebot2_wander, vizbot_wander, rc_car_wander,
    jackal_wander, spot_wander]
  data_mixture: '10 dataset(s), 570 trajectories, 120447 frames (train split): turtlebot2 (59 trajectories,
    11987 frames, 0.0919974 m/sample); vizbot (60 trajectories, 24307 frames, 0.0579345 m/sample); rc_car
    (42 trajectories, 3092 frames, 0.208971 m/sample); jackal (38 trajectories, 2183 frames, 0.302435
    m/sample); spot (41 trajectories, 3090 frames, 0.223898 m/sample); turtlebot2_wander (72 trajectories,
    21889 frames, 0.0699107 m/sample); vizbot_wander (72 trajectories, 37060 frames, 0.0436653 m/sample);
    rc_car_wander (63 trajectories, 6236 frames, 0.173115 m/sample); jackal_wander (55 trajectories, 3703
    frames, 0.251289 m/sample); spot_wander (68 trajectories, 6900 frames, 0.179892 m/sample)'
  metric_waypoint_spacing: 0.0905712
  metric_waypoint_spacing_per_dataset:
    turtlebot2: 0.09199743474862675
    vizbot: 0.05793450483981076
    rc_car: 0.20897073874396505
    jackal: 0.30243479863192246
    spot: 0.2238984190330407
    turtlebot2_wander: 0.0699107204593289
    vizbot_wander: 0.04366530788055317
    rc_car_wander: 0.17311511565486692
    jackal_wander: 0.25128936896100906
    spot_wander: 0.17989210716603987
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
    turtlebot2_wander:
      metric_waypoint_spacing: 0.0699107204593289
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
        train: 72
        test: 18
      frames: 26987
    vizbot_wander:
      metric_waypoint_spacing: 0.04366530788055317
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
        train: 72
        test: 18
      frames: 45610
    rc_car_wander:
      metric_waypoint_spacing: 0.17311511565486692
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
        train: 63
        test: 17
      frames: 7717
    jackal_wander:
      metric_waypoint_spacing: 0.25128936896100906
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
        train: 55
        test: 12
      frames: 4931
    spot_wander:
      metric_waypoint_spacing: 0.17989210716603987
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
        train: 68
        test: 18
      frames: 9023
  frame_rate: [4.0]
  waypoints_normalised: true
  train_split: train
  test_split: test
  train_trajectories: 570
  train_frames: 120447
  data_config: [/work/data/sim5, /work/data/sim6]
export:
  max_abs_error:
    obs_encoding: 4.77e-06
    dist: 6.68e-06
    waypoints: 2.86e-06
    batched_vs_single: 0.0
  tolerance: 0.0001
  batch_sizes_checked: [1, 20]
  opencv_version: 4.6.0
  torch_version: 1.13.0a0
  opset: 10
  exporter: scripts/export_gnm.py
  created: '2026-12-12T23:38:24Z'
