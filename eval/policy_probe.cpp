#include "eval/policy_probe.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "core/errors.h"

namespace gnm::eval {
namespace {

constexpr double kMinDisplacement = 1e-6;  // normalised units: below, a waypoint has no direction

double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

double mean(double sum, int n) {
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

// The direction (rad, left positive) of a point ahead of the robot; straight ahead when the
// point is the robot's own position (no motion has no direction, and a robot that does not
// move keeps facing where it faces).
double directionOf(double x, double y) {
  return std::hypot(x, y) < kMinDisplacement ? 0.0 : std::atan2(y, x);
}

// "Continue the context": the context's last step held for `steps` more steps, as the
// direction of where that leaves the robot.
double continueContext(const std::vector<Pose2>& context, int steps) {
  if (context.size() < 2) return 0.0;
  const Pose2 delta = context[context.size() - 2].relative(context.back());
  Pose2 at;
  for (int i = 0; i < steps; ++i) at = at * delta;
  return directionOf(at.x(), at.y());
}

bool turning(const ProbeBucket& b) {
  return b.kind != PerturbationKind::kLateral && b.magnitude >= kTurningOffsetDeg;
}

void pool(ProbeScore& into, const ProbeScore& s) {
  into.n += s.n;
  into.scored += s.scored;
  into.right += s.right;
  into.heading_error_sum += s.heading_error_sum;
  into.turn_toward_sum += s.turn_toward_sum;
  into.abs_turn_sum += s.abs_turn_sum;
}

std::string bucketName(const ProbeBucket& b) {
  std::ostringstream s;
  s << toString(b.kind) << " " << b.magnitude
    << (b.kind == PerturbationKind::kLateral ? " m" : " deg");
  return s.str();
}

void scoreJson(JsonWriter& j, const std::string& key, const ProbeScore& s) {
  auto number = [&j](const std::string& k, double v) {
    if (std::isfinite(v))
      j.field(k, v);
    else
      j.key(k).null();
  };
  j.key(key).beginObject().field("n", s.n).field("scored", s.scored).field("right", s.right);
  number("right_share", s.rightShare());
  number("heading_error_deg", s.meanHeadingError());
  number("turn_toward_goal_deg", s.meanTurnToward());
  number("abs_turn_deg", s.meanAbsTurn());
  j.endObject();
}

// A figure for the table, "-" where there is none (no state had a right way).
std::string figure(double v, int precision) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(precision) << v;
  return o.str();
}

}  // namespace

double ProbeScore::rightShare() const {
  return scored > 0 ? static_cast<double>(right) / scored
                    : std::numeric_limits<double>::quiet_NaN();
}
double ProbeScore::meanHeadingError() const { return mean(heading_error_sum, n); }
double ProbeScore::meanTurnToward() const { return mean(turn_toward_sum, scored); }
double ProbeScore::meanAbsTurn() const { return mean(abs_turn_sum, n); }
double ProbeBucket::meanBearing() const { return mean(bearing_sum, model.n); }

void ProbeScore::add(double predicted_rad, double bearing_rad) {
  ++n;
  heading_error_sum += std::abs(degrees(wrapAngle(predicted_rad - bearing_rad)));
  abs_turn_sum += std::abs(degrees(predicted_rad));
  if (std::abs(degrees(bearing_rad)) < kMinBearingDeg) return;
  ++scored;
  const double toward = degrees(predicted_rad) * (bearing_rad > 0 ? 1.0 : -1.0);
  turn_toward_sum += toward;
  if (toward >= kTurnDeadbandDeg) ++right;
}

PolicyProbeReport runPolicyProbe(GnmModel& model, const sim::World& world, const RobotConfig& robot,
                                 const PolicyProbeOptions& options) {
  const int len = model.bundle().len_traj_pred;
  if (options.waypoint_index < 0 || options.waypoint_index >= len)
    throw InputError("--waypoint: the model predicts " + std::to_string(len) + " waypoints (0 to " +
                     std::to_string(len - 1) + "), got " + std::to_string(options.waypoint_index));
  PerturbedStateOptions so = options.states;
  so.context_frames = model.contextLength();
  const PerturbedStateSampler sampler(world, robot, so);
  const std::vector<ProbeBase> places = sampler.sample();

  PolicyProbeReport r;
  r.model = model.bundle().yaml_path;
  r.world = world.name();
  r.robot = robot.name;
  r.seed = so.seed;
  r.step = sampler.step();
  r.goal_steps = so.goal_steps;
  r.waypoint_index = options.waypoint_index;
  r.places = static_cast<int>(places.size());
  for (const auto& p : so.perturbations) {
    const double m = std::abs(p.value);
    bool known = false;
    for (const auto& b : r.buckets) known |= b.kind == p.kind && b.magnitude == m;
    if (!known) r.buckets.push_back({p.kind, m, {}, {}, 0});
  }
  std::set<int> routes;
  for (const ProbeBase& place : places) {
    routes.insert(place.route);
    r.skipped += place.skipped;
    for (const PerturbedState& st : place.states) {
      const GnmPrediction pred = model.predict(st.context, place.goal);
      const Waypoint& w = pred.waypoints[options.waypoint_index];
      const double predicted = directionOf(w.x, w.y);
      const double baseline = continueContext(st.context_poses, options.waypoint_index + 1);
      for (auto& b : r.buckets) {
        if (b.kind != st.perturbation.kind || b.magnitude != std::abs(st.perturbation.value))
          continue;
        b.model.add(predicted, st.goal_bearing);
        b.baseline.add(baseline, st.goal_bearing);
        b.bearing_sum += std::abs(degrees(st.goal_bearing));
      }
      ++r.states;
    }
  }
  r.routes = static_cast<int>(routes.size());
  for (const auto& b : r.buckets) {
    if (!turning(b)) continue;
    pool(r.model_turning, b.model);
    pool(r.baseline_turning, b.baseline);
  }
  return r;
}

void writeProbeJson(JsonWriter& j, const PolicyProbeReport& r) {
  j.beginObject().field("model", r.model).field("world", r.world).field("robot", r.robot);
  j.field("seed", static_cast<long long>(r.seed))
      .field("places", r.places)
      .field("routes", r.routes);
  j.field("states", r.states).field("skipped", r.skipped).field("step_m", r.step);
  j.field("goal_steps", r.goal_steps).field("waypoint_index", r.waypoint_index);
  j.field("min_bearing_deg", kMinBearingDeg).field("turn_deadband_deg", kTurnDeadbandDeg);
  j.key("buckets").beginArray();
  for (const auto& b : r.buckets) {
    j.beginObject().field("kind", toString(b.kind)).field("offset", b.magnitude);
    j.field("unit", b.kind == PerturbationKind::kLateral ? "m" : "deg");
    j.field("goal_bearing_deg", b.meanBearing());
    scoreJson(j, "model", b.model);
    scoreJson(j, "continue_context", b.baseline);
    j.endObject();
  }
  j.endArray();
  j.key("turning").beginObject().field("min_offset_deg", kTurningOffsetDeg);
  scoreJson(j, "model", r.model_turning);
  scoreJson(j, "continue_context", r.baseline_turning);
  j.endObject().endObject();
}

void printProbeTable(std::ostream& out, const PolicyProbeReport& r) {
  out << "policy probe: " << r.model << " in " << r.world << ", robot " << r.robot << ", seed "
      << r.seed << "\n"
      << r.states << " states around " << r.places << " places on " << r.routes << " routes ("
      << r.skipped << " skipped: context in an obstacle); context step " << std::setprecision(3)
      << r.step << " m, goal " << r.goal_steps
      << " steps ahead on the route; direction of waypoint " << r.waypoint_index << "\n"
      << "turnable: states whose goal is >= " << kMinBearingDeg
      << " deg off; right: share of those turning toward it; err: mean |direction - goal "
         "bearing|; toward: mean turn toward the goal; |turn|: mean turn either way (deg)\n\n";
  auto cell = [&out](const std::string& text, int width) { out << std::setw(width) << text; };
  out << std::left << std::setw(16) << "offset" << std::right;
  for (const char* h : {"n", "turnable", "bearing"}) cell(h, h[0] == 'n' ? 5 : 9);
  for (const char* who : {" | model", " | context"}) {
    out << who;
    for (const char* h : {"right", "err", "toward", "|turn|"}) cell(h, 7);
  }
  out << "\n";
  // Right-aligned under " | model" and " | context".
  auto scores = [&](const ProbeScore& s, int label) {
    out << " |" << std::string(label, ' ');
    cell(figure(s.rightShare(), 2), 7);
    cell(figure(s.meanHeadingError(), 1), 7);
    cell(figure(s.meanTurnToward(), 1), 7);
    cell(figure(s.meanAbsTurn(), 1), 7);
  };
  auto row = [&](const std::string& name, const ProbeScore& m, const ProbeScore& c,
                 double bearing) {
    out << std::left << std::setw(16) << name << std::right;
    cell(std::to_string(m.n), 5);
    cell(std::to_string(m.scored), 9);
    cell(figure(bearing, 1), 9);
    scores(m, 6);
    scores(c, 8);
    out << "\n";
  };
  for (const auto& b : r.buckets) row(bucketName(b), b.model, b.baseline, b.meanBearing());
  std::ostringstream pooled;
  pooled << "turning >= " << kTurningOffsetDeg;
  double bearing = 0;
  for (const auto& b : r.buckets)
    if (turning(b)) bearing += b.bearing_sum;
  row(pooled.str(), r.model_turning, r.baseline_turning, mean(bearing, r.model_turning.n));
}

}  // namespace gnm::eval
