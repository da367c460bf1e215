# A patrol in the simulated office: from the big room through the door to the room beyond, look
# at a place there twice, and come back to where the recording started. Paths are relative to
# this file. Make the map it names first, from the repository root (the commands between the
# docs-test marks are run by tests/e2e/docs_commands_test.cpp, see CONTRIBUTING.md):
#
# docs-test: begin
#   mkdir -p examples/maps
#   gnm sim world route --world examples/worlds/office.ot --robot locobot --from 2.5,5.3 \
#       --to 7.5,1.2 --margin 0.15 --out examples/maps/office_out.yaml
#   gnm sim world route --world examples/worlds/office.ot --robot locobot --from 7.5,1.2 \
#       --to 2.45,5.6 --margin 0.15 --out examples/maps/office_back.yaml
#   gnm map record --robot locobot --sim examples/worlds/office.ot \
#       --teleop path:examples/maps/office_out.yaml --start 2.5,5.3,1.93 \
#       --out examples/maps/office --dt 1
#   gnm map record --robot locobot --sim examples/worlds/office.ot \
#       --teleop path:examples/maps/office_back.yaml --start 7.5,1.2,-0.31 \
#       --out examples/maps/office --dt 1 --append
#   gnm map edit examples/maps/office -c "name 15 door; add edge 45 46 4; add edge 92 0 4; save"
#   cp examples/maps/office/images/000034.png examples/missions/office_goal.png
#   gnm map prune examples/maps/office --model examples/models/gnm_sim.yaml
#   gnm map link examples/maps/office --model examples/models/gnm_sim.yaml
#   gnm mission check examples/missions/office_patrol.yaml
#   gnm mission run examples/missions/office_patrol.yaml   # docs-test: exit 0|1
# docs-test: end
#
# Why the map is made this way:
# - Edges point the way a traversal was driven, so the way back is a second traversal
#   (`--append`) driven the other way; `gnm plan` says so when a return is missing.
# - Each recording starts turned toward where the other one ends (--start's yaw: the outbound
#   faces the way the return arrives, the return the way the outbound arrived), so at both ends
#   the two traversals see the same place facing the same way. With the shipped model `gnm map
#   link` joins the teach-start end but not the far one (docs/BENCHMARKS.md, "The patrol"), so
#   `add edge` joins the ends by hand: 45 (the outbound's last node) to 46 (the return's first),
#   92 (the return's last) to 0. Named nodes survive pruning; the goal photo is a recorded frame
#   in the room beyond the door, copied before pruning may drop its node.
# - The routes keep 0.15 m beyond the robot's radius (--margin), clear of the door frame.
# Without sim.start the simulated robot starts at the map's first node, as recorded (with a
# person's 0.1 m / 5 degrees of noise). How often the patrol completes: docs/BENCHMARKS.md.
# The format is described in policy/mission.h. `mission run` exits 1 when the patrol does not
# complete: how often it does is a figure to measure, so the docs test takes 0 or 1 from it.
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
