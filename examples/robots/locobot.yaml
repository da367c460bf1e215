# LoCoBot (Kobuki base): the paper's main deployment robot; no training data came from it.
name: locobot
description: LoCoBot on a Kobuki base with a PCB fisheye camera (paper's deployment robot)
sources:
  - "max_v 0.2 m/s, max_w 0.4 rad/s, frame_rate 4 Hz: the authors' deployment robot.yaml (GNM_FACTS.md)"
  - "camera 160x120: the authors' deployment; fisheye FOV and mount height are estimates (not published)"
  - "radius 0.18 m: Kobuki base diameter 354 mm (Kobuki spec sheet)"
drive: differential
max_v: 0.2
max_w: 0.4
frame_rate: 4
max_acc: 0.5
max_alpha: 2.0
geometry:
  radius: 0.18
camera:
  width: 160
  height: 120
  model: fisheye
  fov_deg: 120
  mount_height: 0.45
  pitch_deg: 0
  offset: [0.10, 0.0]
controller:
  type: authors
  waypoint_index: 2
# ROS 1 on the robot (Kobuki base, usb_cam); `--sim W.ot` simulates it instead. Topic names are
# the usual ones for these packages: check yours with `rostopic list`.
driver:
  type: ros
  master_uri: http://localhost:11311
  cmd_vel_topic: /mobile_base/commands/velocity
  image_topic: /usb_cam/image_raw
  odom_topic: /odom
  watchdog_timeout: 0.5
