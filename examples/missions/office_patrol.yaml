# A patrol in the simulated office: go to the door, look around, visit a goal image twice, and
# come back. Paths are relative to this file. Before running it, make the world and the map it
# names (the shipped model goes in examples/models/gnm_sim.yaml):
#
#   gnm sim world generate --style office --seed 3 --size 12x10 --out examples/worlds/office.ot
#   gnm sim world route --world examples/worlds/office.ot --robot locobot --length 8 --out route.yaml
#   gnm map record --robot locobot --sim examples/worlds/office.ot --teleop path:route.yaml \
#       --out examples/maps/office --dt 1
#   gnm map edit examples/maps/office -c "name 5 door; save"
#   cp examples/maps/office/images/000012.png examples/missions/office_goal.png
#   gnm mission check examples/missions/office_patrol.yaml
#   gnm mission run examples/missions/office_patrol.yaml
#
# The format is described in policy/mission.h.
format: gnm-mission/1
robot: locobot                    # from examples/robots/
map: ../maps/office
model: ../models/gnm_sim.yaml
sim:
  world: ../worlds/office.ot      # drop this section to drive the robot's own driver
  seed: 1
defaults:
  time_limit: 120                 # seconds of robot time per go step
  on_failure: abort
steps:
  - go: {name: door}
    on_failure: retry 1           # one more try, then abort
  - wait: 2                       # stopped, e.g. for a door to open
  - repeat: 2
    steps:
      - go: {image: office_goal.png}
        time_limit: 90
        on_failure: skip          # a missed visit does not end the patrol
      - wait: 1
  - go: {node: 0}                 # back to where the recording started
