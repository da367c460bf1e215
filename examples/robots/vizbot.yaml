# Vizbot: a custom Roomba-based robot with a PCB fisheye camera; no Roomba-like data in training.
name: vizbot
description: Roomba-based custom robot with a low fisheye camera (deployment robot)
sources:
  - "radius 0.17 m and the 0.5 m/s drive limit: iRobot Create 2 open interface spec (diameter 340 mm)"
  - "max_v 0.3 m/s: a deployment speed below the Create 2 limit, estimated"
  - "camera height 0.25 m, fisheye 160 deg: estimates for a PCB fisheye on the Roomba's top"
drive: differential
max_v: 0.3
max_w: 1.0
frame_rate: 4
max_acc: 0.5
geometry:
  radius: 0.17
camera:
  width: 160
  height: 120
  model: fisheye
  fov_deg: 160
  mount_height: 0.25
  offset: [0.12, 0.0]
controller:
  type: authors
  waypoint_index: 2
# Custom firmware: the example serial bridge (adapt its wheel protocol to the controller's;
# track 235 mm and 508.8 ticks per turn of a 72 mm wheel are the Create 2 OI spec) and
# the fisheye on V4L2; `--sim W.ot` simulates it instead.
driver:
  type: process
  command: python3
  args: [../bridges/serial_motor_bridge.py, --port, /dev/ttyUSB0, --baud, "115200",
         --track, "0.235", --ticks-per-metre, "2249"]
  startup_timeout: 5
  camera: /dev/video0
  watchdog_timeout: 0.5
