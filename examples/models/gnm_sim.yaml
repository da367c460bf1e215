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
    sha256: df27db87dfa590ba90e97a5425ba43835f8121176e0262b03f3271c6b6ec20c6
    inputs:
      obs_img: [-1, 18, 64, 85]
    outputs:
      obs_encoding: [-1, 512]
  goal_predictor:
    file: gnm_sim.goal.onnx
    sha256: 46e87509df4ed70f53a6e1ed0f85e923a26b4fa781e0e09923b9a9740d5faaa4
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
  source_sha256: 188d4b1d99a3040a9709e74e3a6843240e7cfe77c2690c26ec97c43bc60b0b48
  source_format: gnm-project
  source_class: gnm_model.GNM
  epoch: 1
  train_loss: 0.3005
  train_dist_loss: 16.42556
  train_action_loss: 0.43674
  step: 6246
  steps_per_epoch: 3715
  elapsed_s: 3300.2
  elapsed_min: 55.0
  lr: 1.0e-05
  batch: 64
  seed: 4
  threads: 2
  alpha: 0.5
  augment: true
  light_augment: independent
  light_stops: 1.0
  flip: true
  turn_weight: 2.0
  negative_prob: 0.05
  dataset_balance: proportional
  lr_decay: cosine
  base_lr: 0.0005
  channels_last: true
  world_size: 1
  device: cpu
  amp: false
  sync_bn: false
  command: /work/main/scripts/train.py --data sim5 --data sim6 --data sim7 --out-dir run_v4 --time-budget-min
    55 --lr-decay cosine --augment --flip --turn-weight 2 --threads 2 --seed 4 --init-from /work/main/examples/models/gnm_sim.pth
  git_commit: 55804e3
  torch_version: 1.13.0a0
  init_from: /work/main/examples/models/gnm_sim.pth
  init_format: gnm-project
  last_eval:
    test:
      observations: 200
      pairwise_acc: 0.9288
      pairwise_acc_far: 0.9065
      pairwise_acc_negative: 0.9511
      pairs_far: 17600
      pairs_negative: 4400
      spearman_per_obs: 0.8303
      spearman_pooled: 0.7412
      dist_mae: 2.9175
      waypoint_pairs: 1800
      waypoint_cos_sim: 0.9755
      endpoint_error: 1.328
      mean_waypoint_error: 0.7595
      heading_error_deg: 11.6373
      straight_endpoint_error: 1.9605
      straight_cos_sim: 0.9759
      turn_fraction: 0.22
      endpoint_error_turns: 2.4116
      straight_endpoint_error_turns: 2.5723
      waypoint_cos_sim_turns: 0.8935
      endpoint_gain_vs_straight: 0.3226
      step: 6246
  datasets: [turtlebot2, vizbot, rc_car, jackal, spot, turtlebot2_wander, vizbot_wander, rc_car_wander,
    jackal_wander, spot_wander, turtlebot2_s7, turtlebot2_recovery_s7, vizbot_s7, vizbot_recovery_s7,
    rc_car_s7, rc_car_recovery_s7, jackal_s7, jackal_recovery_s7, spot_s7, spot_recovery_s7]
  data_mixture: '20 dataset(s), 2646 trajectories, 264234 frames (train split): turtlebot2 (60 trajectories,
    17869 frames, 0.0750578 m/sample); vizbot (60 trajectories, 32233 frames, 0.0456006 m/sample); rc_car
    (59 trajectories, 6241 frames, 0.176926 m/sample); jackal (59 trajectories, 4857 frames, 0.254777
    m/sample); spot (58 trajectories, 6490 frames, 0.180604 m/sample); turtlebot2_wander (72 trajectories,
    21889 frames, 0.0699107 m/sample); vizbot_wander (72 trajectories, 37060 frames, 0.0436653 m/sample);
    rc_car_wander (63 trajectories, 6236 frames, 0.173115 m/sample); jackal_wander (55 trajectories, 3703
    frames, 0.251289 m/sample); spot_wander (68 trajectories, 6900 frames, 0.179892 m/sample); turtlebot2_s7
    (47 trajectories, 14705 frames, 0.0638597 m/sample); turtlebot2_recovery_s7 (372 trajectories, 14436
    frames, 0.0638597 m/sample); vizbot_s7 (48 trajectories, 25970 frames, 0.0448522 m/sample); vizbot_recovery_s7
    (383 trajectories, 14889 frames, 0.0448522 m/sample); rc_car_s7 (45 trajectories, 4600 frames, 0.167948
    m/sample); rc_car_recovery_s7 (325 trajectories, 12207 frames, 0.167948 m/sample); jackal_s7 (37 trajectories,
    2940 frames, 0.258401 m/sample); jackal_recovery_s7 (355 trajectories, 12760 frames, 0.258401 m/sample);
    spot_s7 (45 trajectories, 4941 frames, 0.178691 m/sample); spot_recovery_s7 (363 trajectories, 13308
    frames, 0.178691 m/sample)'
  metric_waypoint_spacing: 0.100512
  metric_waypoint_spacing_per_dataset:
    turtlebot2: 0.07505779689582405
    vizbot: 0.04560056111509564
    rc_car: 0.17692576931075157
    jackal: 0.2547771324937705
    spot: 0.1806040868210701
    turtlebot2_wander: 0.0699107204593289
    vizbot_wander: 0.04366530788055317
    rc_car_wander: 0.17311511565486692
    jackal_wander: 0.25128936896100906
    spot_wander: 0.17989210716603987
    turtlebot2_s7: 0.06385970267705451
    turtlebot2_recovery_s7: 0.06385970267705451
    vizbot_s7: 0.044852249812509536
    vizbot_recovery_s7: 0.044852249812509536
    rc_car_s7: 0.16794751477445424
    rc_car_recovery_s7: 0.16794751477445424
    jackal_s7: 0.2584009761647951
    jackal_recovery_s7: 0.2584009761647951
    spot_s7: 0.17869114979563366
    spot_recovery_s7: 0.17869114979563366
  dataset_settings:
    turtlebot2:
      metric_waypoint_spacing: 0.07505779689582405
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim5/sim5/turtlebot2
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
        train: 60
        test: 15
      frames: 22740
    vizbot:
      metric_waypoint_spacing: 0.04560056111509564
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim5/sim5/vizbot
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
      frames: 40245
    rc_car:
      metric_waypoint_spacing: 0.17692576931075157
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim5/sim5/rc_car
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
        train: 59
        test: 15
      frames: 8045
    jackal:
      metric_waypoint_spacing: 0.2547771324937705
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim5/sim5/jackal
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
        train: 59
        test: 15
      frames: 6281
    spot:
      metric_waypoint_spacing: 0.1806040868210701
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim5/sim5/spot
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
        train: 58
        test: 15
      frames: 7994
    turtlebot2_wander:
      metric_waypoint_spacing: 0.0699107204593289
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim6/turtlebot2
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
      weight: 1.0
      data_folder: /tmp/gnmdata/sim6/vizbot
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
      weight: 1.0
      data_folder: /tmp/gnmdata/sim6/rc_car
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
      weight: 1.0
      data_folder: /tmp/gnmdata/sim6/jackal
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
      weight: 1.0
      data_folder: /tmp/gnmdata/sim6/spot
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
    turtlebot2_s7:
      metric_waypoint_spacing: 0.06385970267705451
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim7/turtlebot2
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
        train: 47
        test: 12
      frames: 17892
    turtlebot2_recovery_s7:
      metric_waypoint_spacing: 0.06385970267705451
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 2.0
      data_folder: /tmp/gnmdata/sim7/turtlebot2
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
        train: 372
        test: 95
      frames: 18141
    vizbot_s7:
      metric_waypoint_spacing: 0.044852249812509536
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim7/vizbot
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
        train: 48
        test: 12
      frames: 31971
    vizbot_recovery_s7:
      metric_waypoint_spacing: 0.044852249812509536
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 2.0
      data_folder: /tmp/gnmdata/sim7/vizbot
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
        train: 383
        test: 95
      frames: 18594
    rc_car_s7:
      metric_waypoint_spacing: 0.16794751477445424
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim7/rc_car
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
        train: 45
        test: 12
      frames: 5809
    rc_car_recovery_s7:
      metric_waypoint_spacing: 0.16794751477445424
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 2.0
      data_folder: /tmp/gnmdata/sim7/rc_car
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
        train: 325
        test: 88
      frames: 15501
    jackal_s7:
      metric_waypoint_spacing: 0.2584009761647951
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim7/jackal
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
        train: 37
        test: 8
      frames: 3472
    jackal_recovery_s7:
      metric_waypoint_spacing: 0.2584009761647951
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 2.0
      data_folder: /tmp/gnmdata/sim7/jackal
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
        train: 355
        test: 92
      frames: 15979
    spot_s7:
      metric_waypoint_spacing: 0.17869114979563366
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 1.0
      data_folder: /tmp/gnmdata/sim7/spot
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
        train: 45
        test: 11
      frames: 6217
    spot_recovery_s7:
      metric_waypoint_spacing: 0.17869114979563366
      frame_rate: 4.0
      waypoint_spacing: 1
      end_slack: 0
      weight: 2.0
      data_folder: /tmp/gnmdata/sim7/spot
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
        train: 363
        test: 81
      frames: 16221
  frame_rate: [4.0]
  waypoints_normalised: true
  train_split: train
  test_split: test
  train_trajectories: 2646
  train_frames: 264234
  data_config: [/tmp/gnmdata/sim5, /tmp/gnmdata/sim6, /tmp/gnmdata/sim7]
export:
  max_abs_error:
    obs_encoding: 4.53e-06
    dist: 5.72e-06
    waypoints: 1.43e-06
    batched_vs_single: 0.0
  tolerance: 0.0001
  batch_sizes_checked: [1, 20]
  opencv_version: 4.6.0
  torch_version: 1.13.0a0
  opset: 10
  exporter: scripts/export_gnm.py
  created: '2026-12-22T09:18:38Z'
