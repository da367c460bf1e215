#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "core/json_writer.h"
#include "dataset/perturbed_states.h"
#include "policy/gnm_model.h"
#include "robots/robot_config.h"
#include "robots/sim/world.h"

namespace gnm::eval {

// A goal whose true bearing is within this of straight ahead has no right way to turn: such
// states count toward the heading error, not toward the right-way share.
constexpr double kMinBearingDeg = 5.0;
// A predicted direction within this of straight ahead does not turn either way.
constexpr double kTurnDeadbandDeg = 1.0;
// The summary row pools the heading offsets (moving and stopped) at least this large: those a
// policy must turn out of (issue 23's target: >= 95% turning toward the goal there).
constexpr double kTurningOffsetDeg = 20.0;

struct PolicyProbeOptions {
  PerturbedStateOptions states;  // its context_frames is taken from the model
  int waypoint_index = 2;        // the waypoint whose direction is scored (0-based)
};

// What one predictor did over a set of states.
struct ProbeScore {
  int n = 0;       // states
  int scored = 0;  // states whose goal has a right way to turn (|bearing| >= kMinBearingDeg)
  int right = 0;   // of those, predictions that turned toward the goal
  double heading_error_sum = 0;  // degrees, |predicted direction - true bearing|, over n
  double turn_toward_sum = 0;    // degrees, predicted direction signed toward the goal, over scored
  double abs_turn_sum = 0;       // degrees, |predicted direction| (either way), over n
  double rightShare() const;     // NaN when none scored
  double meanHeadingError() const;
  double meanTurnToward() const;
  double meanAbsTurn() const;
  void add(double predicted_rad, double bearing_rad);
};

// The states of one perturbation kind and offset size (both signs together).
struct ProbeBucket {
  PerturbationKind kind = PerturbationKind::kHeading;
  double magnitude = 0;  // |offset|: degrees or metres
  ProbeScore model, baseline;
  double bearing_sum = 0;  // degrees, |true bearing| over n
  double meanBearing() const;
};

struct PolicyProbeReport {
  std::string model, world, robot;
  std::uint64_t seed = 0;
  int places = 0, routes = 0, states = 0, skipped = 0;
  double step = 0;  // metres between context frames
  int goal_steps = 0;
  int waypoint_index = 0;
  std::vector<ProbeBucket> buckets;            // in the order the perturbations were given
  ProbeScore model_turning, baseline_turning;  // offsets >= kTurningOffsetDeg pooled
};

// Runs the model (the navigator's runtime) on perturbed states of the world's routes (ground
// truth labels the states, nothing is driven) and scores the direction of its predicted
// waypoint against the true direction to the goal, beside a "continue the context" baseline
// that extrapolates the context's own last step (what odometry says the robot was doing).
// InputError for a waypoint index the model does not predict or bad state options.
PolicyProbeReport runPolicyProbe(GnmModel& model, const sim::World& world, const RobotConfig& robot,
                                 const PolicyProbeOptions& options);

void writeProbeJson(JsonWriter& j, const PolicyProbeReport& report);
void printProbeTable(std::ostream& out, const PolicyProbeReport& report);

}  // namespace gnm::eval
