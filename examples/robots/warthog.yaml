# Clearpath Warthog: the Seattle data platform (GNM Table I, dataset 7).
name: warthog
description: Clearpath Warthog skid-steer off-road UGV, Seattle data platform
sources:
  - "max_v 5 m/s: GNM Table I (Seattle); Clearpath spec 18 km/h"
  - "radius 1.0 m: Warthog footprint 1520 x 1380 mm (Clearpath spec)"
  - "max_w 2.0 rad/s, camera at 1.0 m pinhole 90 deg: estimates"
drive: differential
max_v: 5.0
max_w: 2.0
frame_rate: 4
max_acc: 2.0
geometry:
  radius: 1.0
camera:
  width: 160
  height: 120
  model: pinhole
  fov_deg: 90
  mount_height: 1.0
  offset: [0.5, 0.0]
controller:
  type: authors
  waypoint_index: 2
driver:
  type: sim
