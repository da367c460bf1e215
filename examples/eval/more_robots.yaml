# The other shipped robot configurations (examples/robots/) on the validation worlds: an
# Ackermann RC car and ATV (pure pursuit), a TurtleBot2 (fisheye, fast turns), Spot (holonomic)
# and a Warthog. None of them was used to choose a gain; its first run found one stall (a
# TurtleBot2 beside the goal, target behind: robots/controllers/turn_in_place.h). The ATV
# (radius 1.5 m) has no route in the corridors world: those episodes are skipped.
#
#   gnm eval examples/eval/more_robots.yaml --out runs/more_robots
#
# Runtime: 100 episodes in 88 s on the 2-core VM, otherwise idle (2026-12-17, session 4).
format: gnm-eval/1
description: the other shipped robots on the validation worlds
model: ../models/gnm_sim.yaml
methods: [gnm, authors]
robots: [rc_car, turtlebot2, spot, warthog, atv]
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
