// Navigator files: the shipped defaults file is NavigatorOptions' defaults, the authors' recipe
// is a base to change, and bad keys and values name file:line.
#include "policy/navigator_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/errors.h"

namespace gnm {
namespace {

NavigatorOptions parse(const std::string& text) {
  return navigatorOptionsFromNode(ConfigNode::parseString(text, "nav.yaml"));
}

TEST(NavigatorConfig, TheShippedDefaultsFileIsTheDefaults) {
  const NavigatorOptions file =
      loadNavigatorOptions(std::string(GNM_SOURCE_DIR) + "/examples/navigator/default.yaml");
  const NavigatorOptions code;
  EXPECT_EQ(file.close_threshold, code.close_threshold);
  EXPECT_EQ(file.goal_threshold, code.goal_threshold);
  EXPECT_EQ(file.arrival_evidence, code.arrival_evidence);
  EXPECT_EQ(file.subgoal_ahead, code.subgoal_ahead);
  EXPECT_EQ(file.progress_slack, code.progress_slack);
  EXPECT_EQ(file.taught_path_weight, code.taught_path_weight);
  EXPECT_EQ(file.max_step, code.max_step);
  EXPECT_EQ(file.verify_matches, code.verify_matches);
  EXPECT_EQ(file.context_slot_tolerance, code.context_slot_tolerance);
  EXPECT_EQ(file.localizer.relocalise_above, code.localizer.relocalise_above);
  EXPECT_EQ(file.localizer.lost_margin, code.localizer.lost_margin);
  EXPECT_EQ(file.localizer.window_ahead, code.localizer.window_ahead);
  EXPECT_EQ(file.goal_vouch.absent_above, code.goal_vouch.absent_above);
  EXPECT_EQ(file.goal_vouch.unverified_below, code.goal_vouch.unverified_below);
  EXPECT_EQ(file.views.min_consistent, code.views.min_consistent);
  EXPECT_EQ(file.views.max_log_scale, code.views.max_log_scale);
  EXPECT_EQ(file.arrival_views.max_log_scale, code.arrival_views.max_log_scale);
  EXPECT_EQ(file.arrival_views.min_consistent, code.arrival_views.min_consistent);
}

TEST(NavigatorConfig, KeysOverrideTheRecipeTheyStartFrom) {
  const NavigatorOptions o = parse(
      "format: gnm-navigator/1\nrecipe: authors\ngoal_threshold: 2.5\nlocalizer: {window_ahead: "
      "6}\n");
  EXPECT_EQ(o.goal_threshold, 2.5);
  EXPECT_EQ(o.localizer.window_ahead, 6);
  EXPECT_FALSE(o.arrival_evidence);  // the authors' recipe, where not overridden
  EXPECT_EQ(o.taught_path_weight, 0.0);
  EXPECT_TRUE(std::isinf(o.localizer.relocalise_above));
  EXPECT_EQ(parse("format: gnm-navigator/1\ntaught_path_weight: 0\n").taught_path_weight, 0.0);
}

TEST(NavigatorConfig, UnknownKeysAndBadValuesNameFileLineAndKey) {
  auto message = [](const std::string& text) {
    try {
      parse(text);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("format: gnm-navigator/1\ngoal_treshold: 3\n").find("nav.yaml:2"),
            std::string::npos);
  EXPECT_NE(message("format: gnm-navigator/1\ngoal: {absent_abve: 3}\n").find("absent_abve"),
            std::string::npos);
  EXPECT_NE(message("format: gnm-navigator/1\ntaught_path_weight: 2\n").find("taught_path_weight"),
            std::string::npos);
  EXPECT_NE(message("format: gnm-navigator/1\nrecipe: fast\n").find("recipe"), std::string::npos);
  EXPECT_NE(message("format: gnm-navigator/9\n").find("format"), std::string::npos);
}

}  // namespace
}  // namespace gnm
