# TurtleBot2: the GoStanford data platform (GNM Table I, dataset 1).
name: turtlebot2
description: TurtleBot2 (Kobuki) with a spherical camera, GoStanford data platform
sources:
  - "max_v 0.5 m/s: GNM Table I (GoStanford)"
  - "max_w 3.14 rad/s: Kobuki spec (180 deg/s)"
  - "radius 0.18 m: Kobuki base diameter 354 mm"
  - "fisheye 180 deg at 0.3 m: GoStanford's spherical camera, one lens, estimated height"
drive: differential
max_v: 0.5
max_w: 3.14
frame_rate: 4
max_acc: 1.0
max_alpha: 3.0
geometry:
  radius: 0.18
camera:
  width: 160
  height: 120
  model: fisheye
  fov_deg: 180
  mount_height: 0.3
controller:
  type: authors
  waypoint_index: 2
driver:
  type: sim
