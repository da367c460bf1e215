# The degradations on five more worlds (1701-1705, route seed 11), for the six robots of
# degradations_validation.yaml. Made in session 9 and run once, at its final build, after every
# change of that session was chosen: a check on worlds that nothing had seen. Use it to check a
# change, never to find what to change.
#
#   gnm eval examples/eval/degradations_check.yaml --out runs/degradations_check
format: gnm-eval/1
description: degradations on five worlds first run in session 9, six robots
model: ../models/gnm_sim.yaml
methods: [gnm]
robots: [locobot, vizbot, jackal, tello, turtlebot2, rc_car]
worlds:
  office_1701: {generate: {style: office, seed: 1701, size: [14, 12]}}
  corridors_1702: {generate: {style: corridors, seed: 1702, size: [16, 14]}}
  warehouse_1703: {generate: {style: warehouse, seed: 1703, size: [16, 14]}}
  campus_1704: {generate: {style: campus, seed: 1704, size: [20, 20]}}
  trail_1705: {generate: {style: trail, seed: 1705, size: [20, 14]}}
routes: {count: 1, length: 6, seed: 11, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
degradations:
  steering_clipped: {steer_scale: 0.5}
  camera_moved: {camera_height_delta: -0.1, camera_pitch_delta_deg: 10, camera_yaw_delta_deg: 5}
  actuation_damage: {curvature_bias: 0.3}
