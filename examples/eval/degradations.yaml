# The paper's degradations, applied while navigating (the teach traversal is recorded by the
# healthy robot): steering clipped (max_w halved), camera moved (10 cm lower, pitched 10 degrees
# down, turned 5 degrees left) and actuation damage (a pull to the left of 0.3 rad per metre).
#
#   gnm eval examples/eval/degradations.yaml --out runs/degradations
#
# Runtime: 48 episodes in 118 s on the 2-core VM, otherwise idle (2026-12-13, session 3).
format: gnm-eval/1
description: degradations on LoCoBot and Vizbot in held-out worlds
model: ../models/gnm_sim.yaml
methods: [gnm, authors]
robots: [locobot, vizbot]
worlds:
  office_1301: {generate: {style: office, seed: 1301, size: [14, 12]}}
  warehouse_1302: {generate: {style: warehouse, seed: 1302, size: [16, 14]}}
  campus_1303: {generate: {style: campus, seed: 1303, size: [20, 20]}}
routes: {count: 1, length: 6, seed: 1, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
degradations:
  none: {}
  steering_clipped: {steer_scale: 0.5}
  camera_moved: {camera_height_delta: -0.1, camera_pitch_delta_deg: 10, camera_yaw_delta_deg: 5}
  actuation_damage: {curvature_bias: 0.3}
