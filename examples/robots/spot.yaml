# Boston Dynamics Spot: the SCAND-S data platform (GNM Table I, dataset 5).
name: spot
description: Boston Dynamics Spot legged robot (omnidirectional), SCAND-S data platform
sources:
  - "max_v 1.5 m/s: GNM Table I (SCAND-S); Spot spec 1.6 m/s"
  - "radius 0.55 m: Spot body 1100 x 500 mm (Boston Dynamics spec)"
  - "camera at 0.7 m, pinhole 90 deg: estimates for SCAND's body-mounted camera"
drive: holonomic
max_v: 1.5
max_w: 1.0
frame_rate: 4
max_acc: 1.0
velocity_lag: 0.2
geometry:
  radius: 0.55
camera:
  width: 160
  height: 120
  model: pinhole
  fov_deg: 90
  mount_height: 0.7
  offset: [0.3, 0.0]
controller:
  type: holonomic
  waypoint_index: 2
driver:
  type: sim
