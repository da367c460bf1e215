# Frames that do not arrive: the dev suite's office and warehouse, repeat and anywhere, with one
# camera frame in four lost (a USB camera or a Tello on Wi-Fi does this) against the same cells
# with every frame. Tuned on like the dev suite; the robots are the dev suite's.
#
#   gnm eval examples/eval/mission_drops.yaml --out runs/mission_drops
format: gnm-eval/2
description: mission dev suite, dropped frames (tune on this one)
model: ../models/gnm_sim.yaml
methods: [gnm]
robots: [locobot, jackal]
worlds:
  office_2101: {generate: {style: office, seed: 2101, size: [16, 12]}}
  warehouse_2102: {generate: {style: warehouse, seed: 2102, size: [18, 14]}}
scenarios:
  repeat: {kind: repeat, maps: 2, length: 6, seed: 21}
  anywhere: {kind: anywhere, traversals: 2, length: 8, goals: 2, heading_noise_deg: 60, seed: 21}
start_noise: {position: 0.1, yaw_deg: 5}
success_radius: 1.0
limits: {time_factor: 3, min_time: 30, lost_steps: 8}
degradations:
  none: {}
  dropped: {drop_probability: 0.25}
