# The degradations on the validation worlds, for six robots (one route each): a check on
# degradations.yaml, whose gains were chosen on LoCoBot and Vizbot in three worlds. This
# navigator only (add authors to methods for the baseline row).
#
#   gnm eval examples/eval/degradations_validation.yaml --out runs/degradations_validation
#
# Runtime: 90 episodes in 153 s on the 2-core VM, otherwise idle (2026-12-17, session 4).
format: gnm-eval/1
description: degradations on the validation worlds, six robots
model: ../models/gnm_sim.yaml
methods: [gnm]
robots: [locobot, vizbot, jackal, tello, turtlebot2, rc_car]
worlds:
  office_1401: {generate: {style: office, seed: 1401, size: [14, 12]}}
  corridors_1402: {generate: {style: corridors, seed: 1402, size: [16, 14]}}
  warehouse_1403: {generate: {style: warehouse, seed: 1403, size: [16, 14]}}
  campus_1404: {generate: {style: campus, seed: 1404, size: [20, 20]}}
  trail_1405: {generate: {style: trail, seed: 1405, size: [20, 14]}}
routes: {count: 1, length: 6, seed: 5, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
degradations:
  steering_clipped: {steer_scale: 0.5}
  camera_moved: {camera_height_delta: -0.1, camera_pitch_delta_deg: 10, camera_yaw_delta_deg: 5}
  actuation_damage: {curvature_bias: 0.3}
