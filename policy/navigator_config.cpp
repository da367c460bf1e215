#include "policy/navigator_config.h"

#include <limits>

namespace gnm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const NumberRange kSteps = NumberRange::leftOpen(0, kInf);  // > 0, infinity allowed
const NumberRange kNonNegative = NumberRange::closed(0, kInf);
const NumberRange kShare = NumberRange::closed(0, 1);

void readLocalizer(const ConfigNode& n, LocalizerOptions& o) {
  n.allowOnly({"window_behind", "window_ahead", "max_window", "relocalise_above",
               "relocalise_candidates", "lost_margin", "switch_margin", "switch_after",
               "goal_candidates", "goal_lookalikes"});
  const NumberRange count = NumberRange::closed(0, 1000);
  o.window_behind = n.integerOr("window_behind", o.window_behind, count);
  o.window_ahead = n.integerOr("window_ahead", o.window_ahead, count);
  o.max_window =
      n.integerOr("max_window", static_cast<int>(o.max_window), NumberRange::closed(1, 1000));
  o.relocalise_above = n.numberOr("relocalise_above", o.relocalise_above, kSteps);
  o.relocalise_candidates =
      n.integerOr("relocalise_candidates", static_cast<int>(o.relocalise_candidates), count);
  o.lost_margin = n.numberOr("lost_margin", o.lost_margin, kNonNegative);
  o.switch_margin = n.numberOr("switch_margin", o.switch_margin, kNonNegative);
  o.switch_after = n.integerOr("switch_after", o.switch_after, NumberRange::closed(1, 1000));
  o.goal_candidates = n.integerOr("goal_candidates", static_cast<int>(o.goal_candidates), count);
  o.goal_lookalikes = n.integerOr("goal_lookalikes", static_cast<int>(o.goal_lookalikes), count);
}

void readGoal(const ConfigNode& n, GoalVouchOptions& o) {
  n.allowOnly(
      {"check_views", "absent_above", "unverified_below", "same_place_hops", "rival_share"});
  o.check_views = n.booleanOr("check_views", o.check_views);
  o.absent_above = n.numberOr("absent_above", o.absent_above, kSteps);
  o.unverified_below = n.numberOr("unverified_below", o.unverified_below, kNonNegative);
  o.same_place_hops =
      n.integerOr("same_place_hops", o.same_place_hops, NumberRange::closed(0, 100));
  o.rival_share = n.numberOr("rival_share", o.rival_share, kShare);
}

void readViews(const ConfigNode& n, ViewCheckOptions& o) {
  n.allowOnly({"min_features", "min_consistent", "min_scaled", "azimuth_tolerance",
               "log_scale_tolerance", "max_log_scale", "min_elevation"});
  const NumberRange count = NumberRange::closed(0, 10000);
  o.min_features = n.integerOr("min_features", o.min_features, count);
  o.min_consistent = n.integerOr("min_consistent", o.min_consistent, count);
  o.min_scaled = n.integerOr("min_scaled", o.min_scaled, count);
  o.azimuth_tolerance =
      n.numberOr("azimuth_tolerance", o.azimuth_tolerance, NumberRange::leftOpen(0, 1));
  o.log_scale_tolerance =
      n.numberOr("log_scale_tolerance", o.log_scale_tolerance, NumberRange::leftOpen(0, 2));
  o.max_log_scale = n.numberOr("max_log_scale", o.max_log_scale, NumberRange::leftOpen(0, 2));
  o.min_elevation = n.numberOr("min_elevation", o.min_elevation, NumberRange::closed(0, 1));
}

}  // namespace

NavigatorOptions navigatorOptionsFromNode(const ConfigNode& root) {
  root.allowOnly({"format",
                  "recipe",
                  "arrival_views",
                  "localizer",
                  "goal",
                  "views",
                  "close_threshold",
                  "goal_threshold",
                  "arrival_evidence",
                  "advance_on_subgoal_distance",
                  "subgoal_ahead",
                  "progress_slack",
                  "bearing_gain",
                  "taught_path_weight",
                  "weak_localisation_above",
                  "parallax_fix",
                  "max_step",
                  "max_turn_step",
                  "cautious_start",
                  "start_search_turn",
                  "bridge_lost",
                  "verify_matches",
                  "context_slot_tolerance"});
  if (root.string("format") != "gnm-navigator/1") root.fail("format", "gnm-navigator/1");
  NavigatorOptions o = root.choiceOr("recipe", "gnm", {"gnm", "authors"}) == "authors"
                           ? NavigatorOptions::authors()
                           : NavigatorOptions();
  if (const auto n = root.optionalChild("localizer")) readLocalizer(*n, o.localizer);
  if (const auto n = root.optionalChild("goal")) readGoal(*n, o.goal_vouch);
  if (const auto n = root.optionalChild("views")) readViews(*n, o.views);
  if (const auto n = root.optionalChild("arrival_views")) readViews(*n, o.arrival_views);
  o.close_threshold = root.numberOr("close_threshold", o.close_threshold, kSteps);
  o.goal_threshold = root.numberOr("goal_threshold", o.goal_threshold, kSteps);
  o.arrival_evidence = root.booleanOr("arrival_evidence", o.arrival_evidence);
  o.advance_on_subgoal_distance =
      root.booleanOr("advance_on_subgoal_distance", o.advance_on_subgoal_distance);
  o.subgoal_ahead = root.integerOr("subgoal_ahead", o.subgoal_ahead, NumberRange::closed(0, 100));
  o.progress_slack = root.numberOr("progress_slack", o.progress_slack, kNonNegative);
  o.bearing_gain = root.numberOr("bearing_gain", o.bearing_gain, NumberRange::closed(0, 10));
  o.taught_path_weight = root.numberOr("taught_path_weight", o.taught_path_weight, kShare);
  o.weak_localisation_above =
      root.numberOr("weak_localisation_above", o.weak_localisation_above, kSteps);
  o.parallax_fix = root.booleanOr("parallax_fix", o.parallax_fix);
  o.max_step = root.numberOr("max_step", o.max_step, NumberRange::closed(0, 100));
  o.max_turn_step = root.numberOr("max_turn_step", o.max_turn_step, NumberRange::closed(0, 10));
  o.cautious_start = root.numberOr("cautious_start", o.cautious_start, NumberRange::closed(0, 100));
  o.start_search_turn =
      root.numberOr("start_search_turn", o.start_search_turn, NumberRange::closed(0, 100));
  o.bridge_lost = root.numberOr("bridge_lost", o.bridge_lost, NumberRange::closed(0, 1000));
  o.verify_matches =
      root.integerOr("verify_matches", o.verify_matches, NumberRange::closed(0, 10000));
  o.context_slot_tolerance = root.numberOr("context_slot_tolerance", o.context_slot_tolerance,
                                           NumberRange::leftOpen(0, 2));
  return o;
}

NavigatorOptions loadNavigatorOptions(const std::string& path) {
  return navigatorOptionsFromNode(ConfigNode::loadFile(path));
}

}  // namespace gnm
