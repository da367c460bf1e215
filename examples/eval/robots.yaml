# The four deployment robots of the paper on held-out worlds: LoCoBot and Tello were never in
# the training data; Vizbot and Jackal were (as simulated embodiments of the same configs).
#
#   gnm eval examples/eval/robots.yaml --out runs/robots
#
# Runtime: 48 episodes in 97 s on the 2-core VM, otherwise idle (2026-12-13, session 3).
format: gnm-eval/1
description: the four deployment robots on held-out worlds
model: ../models/gnm_sim.yaml
methods: [gnm, authors]
robots: [locobot, tello, vizbot, jackal]
worlds:
  office_1201: {generate: {style: office, seed: 1201, size: [14, 12]}}
  warehouse_1202: {generate: {style: warehouse, seed: 1202, size: [16, 14]}}
  campus_1203: {generate: {style: campus, seed: 1203, size: [20, 20]}}
routes: {count: 2, length: 6, seed: 1, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
