# The degradations on five more worlds (1501-1505, route seed 7), for the six robots of
# degradations_validation.yaml. Made in session 7 as a check on worlds nothing had been tuned
# on; its moved-camera failures were then diagnosed, and one change (the median bearing no
# longer sets the first heading) came from them, so degradations_unseen.yaml is the clean check.
#
#   gnm eval examples/eval/degradations_fresh.yaml --out runs/degradations_fresh
format: gnm-eval/1
description: degradations on five untouched worlds, six robots
model: ../models/gnm_sim.yaml
methods: [gnm]
robots: [locobot, vizbot, jackal, tello, turtlebot2, rc_car]
worlds:
  office_1501: {generate: {style: office, seed: 1501, size: [14, 12]}}
  corridors_1502: {generate: {style: corridors, seed: 1502, size: [16, 14]}}
  warehouse_1503: {generate: {style: warehouse, seed: 1503, size: [16, 14]}}
  campus_1504: {generate: {style: campus, seed: 1504, size: [20, 20]}}
  trail_1505: {generate: {style: trail, seed: 1505, size: [20, 14]}}
routes: {count: 1, length: 6, seed: 7, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
degradations:
  steering_clipped: {steer_scale: 0.5}
  camera_moved: {camera_height_delta: -0.1, camera_pitch_delta_deg: 10, camera_yaw_delta_deg: 5}
  actuation_damage: {curvature_bias: 0.3}
