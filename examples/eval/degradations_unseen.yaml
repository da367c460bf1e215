# The degradations on five more worlds (1601-1605, route seed 9), for the six robots of
# degradations_validation.yaml: the check kept unseen. Session 7 diagnosed failures on
# degradations_validation's and degradations_fresh's worlds; this suite's runs were only scored.
# Use it to check a change, never to find what to change, or it is spent too.
#
#   gnm eval examples/eval/degradations_unseen.yaml --out runs/degradations_unseen
format: gnm-eval/1
description: degradations on five worlds kept unseen, six robots
model: ../models/gnm_sim.yaml
methods: [gnm]
robots: [locobot, vizbot, jackal, tello, turtlebot2, rc_car]
worlds:
  office_1601: {generate: {style: office, seed: 1601, size: [14, 12]}}
  corridors_1602: {generate: {style: corridors, seed: 1602, size: [16, 14]}}
  warehouse_1603: {generate: {style: warehouse, seed: 1603, size: [16, 14]}}
  campus_1604: {generate: {style: campus, seed: 1604, size: [20, 20]}}
  trail_1605: {generate: {style: trail, seed: 1605, size: [20, 14]}}
routes: {count: 1, length: 6, seed: 9, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
degradations:
  steering_clipped: {steer_scale: 0.5}
  camera_moved: {camera_height_delta: -0.1, camera_pitch_delta_deg: 10, camera_yaw_delta_deg: 5}
  actuation_damage: {curvature_bias: 0.3}
