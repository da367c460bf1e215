# A validation suite: five worlds of five styles and route seed 5, none of them used to choose a
# gain or a rule (the other suites were). All four deployment robots, both methods.
#
#   gnm eval examples/eval/validation.yaml --out runs/validation
#
# Runtime: 80 episodes in 165 s on the 2-core VM, otherwise idle (2026-12-17, session 4).
format: gnm-eval/1
description: validation worlds, not used for tuning
model: ../models/gnm_sim.yaml
methods: [gnm, authors]
robots: [locobot, tello, vizbot, jackal]
worlds:
  office_1401: {generate: {style: office, seed: 1401, size: [14, 12]}}
  corridors_1402: {generate: {style: corridors, seed: 1402, size: [16, 14]}}
  warehouse_1403: {generate: {style: warehouse, seed: 1403, size: [16, 14]}}
  campus_1404: {generate: {style: campus, seed: 1404, size: [20, 20]}}
  trail_1405: {generate: {style: trail, seed: 1405, size: [20, 14]}}
routes: {count: 2, length: 6, seed: 5, margin: 0.15}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
