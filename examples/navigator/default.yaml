# The navigator's options with their defaults (policy/navigator.h says what each one does).
# Give a copy to `gnm navigate goal --navigator FILE` and change what you need; keys left out
# keep these values. `recipe: authors` starts from the authors' deployment recipe instead.
format: gnm-navigator/1
recipe: gnm
close_threshold: 3.0          # steps: a subgoal this near is passed for the next one
goal_threshold: 3.0           # steps: near the goal, where the arrival check starts
arrival_evidence: true        # reached only where the frame shows the goal's image
advance_on_subgoal_distance: true
subgoal_ahead: 1              # steer toward the node this many after the estimate
progress_slack: 0.5           # m the estimate may run ahead of odometry (0: off)
bearing_gain: 1.0             # turn the GNM's waypoints by the visual bearing (0: off)
taught_path_weight: 1.0       # share of the waypoints from the taught path (0: the GNM's alone)
weak_localisation_above: 10.0 # steps: a weaker estimate is not trusted to re-anchor
parallax_fix: true            # fix the pose sideways from two node images
max_step: 0.25                # m per control period at most (0: no cap)
max_turn_step: 0.35           # rad per control period at most (0: no cap)
cautious_start: 0.5           # m driven at half the cap until the first sideways fix
start_search_turn: 6.283185   # rad turned in place at most, looking for a view the map knows,
                              # when the first frame shows no single place of it (0: off)
bridge_lost: 1.5              # m driven on odometry while lost
verify_matches: 30            # feature matches that overrule the model's place (0: off)
context_slot_tolerance: 1.5   # frame periods a context slot may be off (dropped frames)
localizer:
  window_behind: 1
  window_ahead: 4
  max_window: 32
  relocalise_above: 15.0      # steps: above this everywhere in the window, search the map
  relocalise_candidates: 16
  lost_margin: 2.0            # steps the best node must beat the median by, or lost
  switch_margin: 1.0
  switch_after: 3
  goal_candidates: 16
  goal_lookalikes: 8
goal:                         # where a goal photo is in the map (policy/goal_voucher.h)
  check_views: true
  absent_above: 10.0          # steps: farther from every node by the model is absent
  unverified_below: 3.0       # steps: no view shared, taken on the model's word only under this
  same_place_hops: 3
  rival_share: 0.75
views:                        # whether two views are the same place (policy/view_check.h)
  min_features: 40
  min_consistent: 15
  min_scaled: 5
  azimuth_tolerance: 0.07     # rad
  log_scale_tolerance: 0.15
  max_log_scale: 0.3
  min_elevation: 0.05         # rad
arrival_views:                # the current frame against the goal's image: reached
  min_features: 40
  min_consistent: 15
  min_scaled: 5
  azimuth_tolerance: 0.07
  log_scale_tolerance: 0.15
  max_log_scale: 0.15         # tighter: reached only where the photo was taken
  min_elevation: 0.05
