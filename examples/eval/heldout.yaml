# Held-out worlds: five generated worlds of five styles, none of them a training world (the
# collector seeds its worlds with 64-bit hashes; eval seeds are >= 1000 and small), for LoCoBot
# (never in the training data) and Vizbot.
# Each (world, robot, route): the scripted teach traversal, then both methods navigate from
# near its start to its last frame.
#
#   gnm eval examples/eval/heldout.yaml --out runs/heldout
#
# Runtime: 40 episodes in 110 s on the 2-core VM, otherwise idle (2026-12-13, session 3).
format: gnm-eval/1
description: held-out worlds of five styles
model: ../models/gnm_sim.yaml
methods: [gnm, authors]
robots: [locobot, vizbot]
worlds:
  office_1101: {generate: {style: office, seed: 1101, size: [14, 12]}}
  corridors_1102: {generate: {style: corridors, seed: 1102, size: [16, 14]}}
  warehouse_1103: {generate: {style: warehouse, seed: 1103, size: [16, 14]}}
  campus_1104: {generate: {style: campus, seed: 1104, size: [20, 20]}}
  trail_1105: {generate: {style: trail, seed: 1105, size: [20, 14]}}
routes: {count: 2, length: 6, seed: 1, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
