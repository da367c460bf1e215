#include "policy/navigator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/errors.h"
#include "robots/controllers/turn_in_place.h"

namespace gnm {

// The model labels unrelated images 20 steps and related ones 0..20 ahead; from a moving
// context a sim-trained model puts even the node the robot is at 12-15 steps away, so the
// navigator relocalises (and finally gives up as lost) only when the whole window looks unrelated.
constexpr double kRelocaliseAbove = 15.0;
// With gnm_sim, the static context of a robot waiting at the start put the right node 2.8 steps
// under the median of the 16 scored (15.9 against 18.7, office_1201), where the absolute rule
// called it lost; views the map has never seen score alike (the unit test's case).
constexpr double kLostMargin = 2.0;
// Enough for any GNM head (the authors' predict 5); the blend uses as many as the model gave.
constexpr std::size_t kTaughtWaypoints = 8;
// Fixes from the robot's motion: the frames kept, and how far back a partner frame may be
// (corners tracked from the map image into both must still find them).
constexpr std::size_t kMotionFrames = 6;
constexpr double kMaxMotionBaseline = 0.5;  // m
NavigatorOptions::NavigatorOptions() {
  localizer.relocalise_above = kRelocaliseAbove;
  localizer.lost_margin = kLostMargin;
}

NavigatorOptions NavigatorOptions::authors() {
  NavigatorOptions o;
  o.localizer.window_behind = 4;
  o.localizer.window_ahead = 4;
  o.localizer.relocalise_above = std::numeric_limits<double>::infinity();
  o.localizer.lost_margin = std::numeric_limits<double>::infinity();
  o.localizer.switch_margin = 0.0;
  o.localizer.switch_after = 1;
  o.close_threshold = 3.0;
  o.goal_threshold = std::numeric_limits<double>::infinity();
  o.goal_vouch.check_views = false;
  o.goal_vouch.absent_above = std::numeric_limits<double>::infinity();
  o.arrival_evidence = false;
  o.advance_on_subgoal_distance = false;
  o.subgoal_ahead = 0;
  o.progress_slack = 0.0;
  o.bearing_gain = 0.0;
  o.taught_path_weight = 0.0;
  o.max_step = 0.0;
  o.max_turn_step = 0.0;
  o.cautious_start = 0.0;
  o.bridge_lost = 0.0;
  o.verify_matches = 0;
  o.parallax_fix = false;
  o.start_search_turn = 0.0;
  return o;
}

Navigator::Navigator(const TopoMap& map, NodeImages& images, NavigatorModel& model,
                     NodeEmbeddings& embeddings, const WaypointController& controller,
                     const RobotConfig& robot, NavigatorOptions options)
    : map_(map),
      images_(images),
      model_(model),
      controller_(controller),
      robot_(robot),
      options_(options),
      localizer_(map, images, model, embeddings, options.localizer),
      bearing_(robot.camera),
      views_(bearing_.matcher(), options.views),
      voucher_(map, images, model, localizer_, views_, options.goal_vouch),
      parallax_(bearing_.matcher()),
      tracker_(map, robot, options.taught),
      verifier_(bearing_, options.verify_matches),
      planner_(map),
      buffer_(model.contextLength() - 1, 1.0 / robot.frame_rate, options.context_slot_tolerance),
      gate_({.slack = options.progress_slack}),
      subgoals_({.close_threshold = options.close_threshold,
                 .ahead = options.subgoal_ahead,
                 .advance_when_near = options.advance_on_subgoal_distance}),
      arrival_(bearing_.matcher(),
               {.views = options.arrival_views, .goal_threshold = options.goal_threshold}),
      blend_(
          {.bearing_gain = options.bearing_gain, .taught_path_weight = options.taught_path_weight}),
      limit_({.max_step = options.max_step,
              .cautious_start = options.cautious_start,
              .max_turn_step = options.max_turn_step}),
      search_({.max_turn = options.start_search_turn}) {
  if (map.nodeCount() == 0) throw InputError("the map has no nodes to navigate over");
  if (!(options_.close_threshold > 0) || !(options_.goal_threshold > 0))
    throw std::invalid_argument("Navigator: close and goal thresholds must be > 0");
  if (!(options_.taught_path_weight >= 0 && options_.taught_path_weight <= 1))
    throw std::invalid_argument("Navigator: taught_path_weight must be in [0, 1]");
  if (!(options_.max_step >= 0) || !(options_.bridge_lost >= 0) || !(options_.cautious_start >= 0))
    throw std::invalid_argument("Navigator: max_step, bridge_lost and cautious_start must be >= 0");
}

void Navigator::setGoal(NodeId goal) {
  map_.node(goal);  // InputError for an unknown node
  goal_ = goal;
  goal_image_.release();
  arrival_.forgetGoal();
  goal_place_.clear();
  goal_place_turns_.clear();
  setPath({});
}

void Navigator::setPath(std::vector<NodeId> path) {
  path_ = std::move(path);
  gate_.setPath(map_, path_);
  localizer_.setPath(path_);
  tracker_.setPath(path_);
}

bool Navigator::gate(Localization& loc) {
  if (!gate_.hold(loc)) return false;
  localizer_.setEstimate(*loc.node);
  return true;
}

GoalVouch Navigator::setGoalImage(const cv::Mat& image) {
  if (image.empty()) throw InputError("the goal image is empty");
  const GoalVouch vouch = voucher_.vouch(image);
  if (!vouch.accepted()) throw GoalRefused(vouch.explain(map_));
  setGoal(vouch.node);
  goal_image_ = image;
  goal_place_ = vouch.place;
  goal_place_turns_ = vouch.place_turns;
  return vouch;
}

void Navigator::reset() {
  buffer_.clear();
  localizer_.reset();
  setPath({});
  last_odometry_.reset();
  since_fix_ = 0;
  recent_.clear();
  place_confirmed_ = false;
  fixed_this_run_ = false;
  driven_this_run_ = 0;
  approach_.reset();
  search_.reset();
  looked_at_start_ = false;
}

void Navigator::checkPrediction(const GnmPrediction& p) {
  bool ok = std::isfinite(p.distance) && !p.waypoints.empty();
  for (const Waypoint& w : p.waypoints)
    ok = ok && std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.cos_yaw) &&
         std::isfinite(w.sin_yaw);
  if (!ok) throw ModelError("the model returned a non-finite distance or waypoint");
}

std::vector<NormalisedWaypoint> Navigator::toWaypoints(const GnmPrediction& p) const {
  std::vector<NormalisedWaypoint> out;
  out.reserve(p.waypoints.size());
  for (const Waypoint& w : p.waypoints) out.push_back({w.x, w.y, w.cos_yaw, w.sin_yaw});
  return out;
}

namespace {

std::string fmt(const char* format, double a, double b = 0) {
  char text[160];
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

std::string nodeAt(NodeId node, double steps) {
  return "node " + std::to_string(node) + fmt(" at %.1f steps", steps);
}

}  // namespace

NavigatorStep Navigator::step(const Frame& frame) {
  if (goal_ < 0) throw std::logic_error("Navigator::step before a goal was set");
  NavigatorStep s;
  if (last_odometry_) {
    const double moved = (frame.odometry.translation() - last_odometry_->translation()).norm();
    gate_.drove(moved);
    since_fix_ += moved;
    driven_this_run_ += moved;
  }
  last_odometry_ = frame.odometry;
  buffer_.push(frame);
  const auto context = buffer_.context();
  if (!context) return s;
  s.ready = true;
  s.context_span = ContextBuffer::span(*context);
  std::vector<cv::Mat> images;
  images.reserve(context->size());
  for (const Frame& f : *context) images.push_back(f.image);

  // A run may start at its goal (a mission's second visit): the first step looks for it in the
  // frame before anything else, wherever the localiser puts the robot.
  if (!looked_at_start_) {
    looked_at_start_ = true;
    NavigatorStep probe;
    if (options_.arrival_evidence && confirmArrival(images, probe, std::nullopt) &&
        arrival_.lastView() && arrival_.lastView()->same_place) {
      s.reached = true;
      s.subgoal = goal_;
      s.arrival = "at the start: " + probe.arrival;
      s.decide("arrival", s.arrival);
      return s;
    }
    // Where the run starts, the map has not said: the frame placed like a goal photo (one place
    // of the map shares its view) seeds the localiser, which otherwise takes the model's best of
    // a static context and picks look-alikes metres away.
    if (options_.goal_vouch.check_views && !localizer_.estimate()) {
      const GoalVouch start = voucher_.vouch(images.back());
      if (start.verdict == GoalVouch::Verdict::kVouched) {
        localizer_.setEstimate(start.node);
        s.decide("start",
                 "the first frame shares its view with node " + std::to_string(start.node));
      } else if (search_.possible(robot_) && start.verdict != GoalVouch::Verdict::kModelOnly) {
        // Facing a way the map has no single view of: look around before driving on a guess.
        // (A view too bare to judge is left to the model: turning finds no texture.)
        search_.begin(frame.odometry.yaw());
        s.decide("search",
                 "the first frame shares its view with no single place of the map: turning in "
                 "place to look for one");
      }
    }
  } else if (search_.active()) {
    const GoalVouch seen = voucher_.vouch(images.back());
    if (seen.verdict == GoalVouch::Verdict::kVouched) {
      search_.stop();
      localizer_.setEstimate(seen.node);
      s.decide("search", "node " + std::to_string(seen.node) +
                             fmt(" shares the view, after turning %.0f deg",
                                 search_.turned() * 180 / std::numbers::pi));
    }
  }
  if (search_.active()) {
    if (const auto turn = search_.turn(frame.odometry.yaw(), robot_)) {
      s.command = limit_.limit(*turn, robot_.frame_rate, false);
      s.decide("search", fmt("turned %.0f deg, no place of the map shares the view yet",
                             search_.turned() * 180 / std::numbers::pi));
      return s;
    }
    s.decide("search",
             "turned a full circle without a view the map knows: going on the model's guess");
  }

  // Stages localise, verify, gate.
  s.localization = localizer_.update(images);
  const Localization& loc = s.localization;
  if (loc.lost || !loc.node)
    s.decide("localise", "lost: no node scored under the relocalise threshold");
  else
    s.decide("localise", nodeAt(*loc.node, loc.distance) +
                             (loc.relocalised ? " (searched the whole map)" : ""));
  s.verified = verifyPlace(images.back(), s.localization);
  if (s.verified)
    s.decide("verify", "feature matches place the robot at node " + std::to_string(*loc.node));
  const std::optional<NodeId> proposed = loc.node;
  s.gated = gate(s.localization);
  if (s.gated)
    s.decide("gate", "node " + std::to_string(*proposed) + " is further along than odometry " +
                         "allows: held at node " + std::to_string(*loc.node));
  if (!std::isfinite(loc.distance) && loc.node)
    throw ModelError("the model returned a non-finite distance while localising");
  NodeId here = -1;
  if (loc.lost || !loc.node) {
    const bool can_bridge = options_.taught_path_weight > 0 && tracker_.available() &&
                            since_fix_ <= options_.bridge_lost;
    const auto nearest = can_bridge ? tracker_.deadReckon(frame.odometry) : std::nullopt;
    if (!nearest) {
      s.lost = true;
      return s;
    }
    s.bridged = true;
    here = path_[*nearest];
    localizer_.setEstimate(here);  // the window moves with the robot
    s.decide("localise",
             fmt("bridged on odometry (%.2f m since the last fix) to node ", since_fix_) +
                 std::to_string(here));
  } else {
    since_fix_ = 0;
    here = *loc.node;
    if (s.verified || loc.distance <= options_.weak_localisation_above) place_confirmed_ = true;
  }

  // Stage plan.
  if (std::find(path_.begin(), path_.end(), here) == path_.end()) {
    const auto planned = planToGoal(here);
    if (!planned) {
      s.no_path = true;
      s.decide("plan", "no path from node " + std::to_string(here) + " to the goal");
      return s;
    }
    setPath(planned->nodes);
    gate(s.localization);  // anchors the gate at the estimate
    s.replanned = true;
    s.decide("plan", std::to_string(planned->nodes.size()) + " nodes from node " +
                         std::to_string(here) + " to node " + std::to_string(path_.back()));
  }
  std::size_t i = std::find(path_.begin(), path_.end(), here) - path_.begin();
  s.remaining = path_.size() - 1 - i;

  // Stage taught: dead-reckon along the taught path, the pose corrected by the nearest node's
  // image.
  const std::optional<TaughtPathStep> taught = trackTaughtPath(i, frame, images, s);
  // The model's distance may start the arrival check only where the taught path agrees the
  // robot is near.
  bool may_reach = true;
  bool at_taught_end = false;
  if (taught) {
    s.taught_pose = tracker_.pose();
    s.mount_yaw = tracker_.mountYaw();
    s.taught_remaining = taught->remaining;
    const double step_m = options_.max_step > 0
                              ? std::min(options_.max_step, robot_.metresPerWaypointUnit())
                              : robot_.metresPerWaypointUnit();
    may_reach = taught->remaining <= std::max(0.5, 3 * step_m);
    // At the path's end (within half a control period's travel): reached only where the frame
    // shows the goal's image. The end of the path is where the map's odometry says the goal
    // node is, dead-reckoned from wherever the localiser put the robot.
    at_taught_end = path_.back() == goal_ && taught->remaining <= std::max(0.05, 0.5 * step_m);
    if (at_taught_end && confirmArrival(images, s, std::nullopt)) {
      s.reached = true;
      s.subgoal = goal_;
      s.subgoal_distance = loc.distance;
      return s;
    }
  }

  // Stages arrival and subgoal. At the goal node: reached where the frame shows its image,
  // unless the goal is a photo to close in on.
  if (may_reach && here == goal_ && goal_image_.empty() && loc.distance < options_.goal_threshold &&
      confirmArrival(images, s, std::nullopt)) {
    s.reached = true;
    s.subgoal = goal_;
    s.subgoal_distance = loc.distance;
    return s;
  }
  GnmPrediction p;
  cv::Mat target_image;
  if (here == goal_ && !goal_image_.empty()) {
    target_image = goal_image_;
    p = model_.predict(images, goal_image_);
    checkPrediction(p);
    s.subgoal_distance = p.distance;
    s.decide("subgoal", fmt("the goal image at %.1f steps", p.distance));
    if (may_reach && p.distance < options_.goal_threshold &&
        confirmArrival(images, s, p.distance)) {
      s.reached = true;
      return s;
    }
  } else {
    const auto choice =
        subgoals_.select(i, path_.size(), loc.distance, [&](std::size_t k) -> double {
          p = model_.predict(images, images_.get(map_.node(path_[k])));
          checkPrediction(p);
          return p.distance;
        });
    const std::size_t target = choice.index;
    s.subgoal = path_[target];
    s.subgoal_distance = p.distance;
    target_image = images_.get(map_.node(path_[target]));
    s.decide("subgoal", nodeAt(path_[target], p.distance) + ", " + std::to_string(target - i) +
                            " ahead of the estimate");
    if (may_reach && path_[target] == goal_ && goal_image_.empty() &&
        p.distance < options_.goal_threshold && confirmArrival(images, s, p.distance)) {
      s.reached = true;
      return s;
    }
  }

  // Stage approach: near the goal by the map, not by the frame. The taught path has nothing
  // left to replay; a visual servo on the goal's image closes in (or, without matches to servo
  // on, the GNM's waypoints turned by the bearing).
  const bool approaching =
      options_.arrival_evidence && (at_taught_end || (!taught && !s.arrival.empty()));
  std::vector<NormalisedWaypoint> servo;
  if (approaching) {
    s.unconfirmed_end = true;
    if (!approach_.started()) {
      // The photo's heading is known from its node's; the robot may face off the node's own
      // heading at the end of the taught path (the tracker knows by how much).
      const auto off = taught && path_.back() == goal_ ? tracker_.turnToEndHeading() : std::nullopt;
      approach_.begin(driven_this_run_, frame.odometry.yaw(), off.value_or(0.0));
    }
    const FinalApproach::Proposal proposal =
        approach_.propose(driven_this_run_, frame.odometry.yaw(), arrival_.lastView(), photoTurn());
    if (proposal.give_up) {
      s.approach_failed = true;
      s.decide("approach", "gave up: nothing left to try, or its distance driven");
      return s;
    }
    servo = proposal.waypoints;
    s.decide("approach", servo.empty() ? "nothing to servo on: the GNM's waypoints approach"
                                       : "servoing on the goal's image");
  }

  // Stage waypoints: the GNM's (or the servo's), turned by the bearing, blended with the
  // taught path's.
  s.waypoints = servo.empty() ? toWaypoints(p) : servo;
  const double weight = taught && !approaching ? options_.taught_path_weight : 0.0;
  if (servo.empty() && blend_.wantsBearing(weight) && !target_image.empty()) {
    if (const auto b = bearing_.estimate(images.back(), target_image)) {
      s.bearing = blend_.turnFor(b->bearing);
      WaypointBlend::turn(s.waypoints, *s.bearing);
    }
  }
  if (weight > 0) WaypointBlend::blend(s.waypoints, taught->waypoints, weight);
  s.decide("waypoints", (servo.empty() ? fmt("GNM %.2f, taught path %.2f", 1 - weight, weight)
                                       : std::string("servo")) +
                            (s.bearing && weight < 1 ? fmt(", turned %.1f deg by the bearing",
                                                           *s.bearing * 180.0 / std::numbers::pi)
                                                     : ""));

  // Stage limit.
  const bool cautious = limit_.cautious(approaching, fixed_this_run_, driven_this_run_);
  const VelocityCommand wanted =
      turnInPlaceIfStalled(controller_.compute(s.waypoints, robot_), s.waypoints, robot_);
  s.command = limit_.limit(wanted, robot_.frame_rate, cautious);
  if (s.command.w != wanted.w || s.command.v != wanted.v || s.command.vy != wanted.vy)
    s.decide("limit",
             fmt("%.2f m/s, ", std::hypot(wanted.v, wanted.vy)) +
                 fmt("%.2f rad/s scaled by %.2f", wanted.w,
                     wanted.w != 0 ? s.command.w / wanted.w
                                   : std::hypot(s.command.v, s.command.vy) /
                                         std::hypot(wanted.v, wanted.vy)) +
                 (cautious ? " (cautious: not yet fixed against the map, or approaching)" : ""));
  return s;
}

std::optional<TaughtPathStep> Navigator::trackTaughtPath(std::size_t i, const Frame& frame,
                                                         const std::vector<cv::Mat>& images,
                                                         NavigatorStep& s) {
  if (!(options_.taught_path_weight > 0 && tracker_.available())) return std::nullopt;
  const Localization& loc = s.localization;
  const bool weak = !s.verified && !s.bridged && loc.distance > options_.weak_localisation_above;
  const auto reference = tracker_.predict(i, frame.odometry, weak);
  if (!reference) return std::nullopt;
  Pose2 robot;
  if (const auto fix = parallaxFix(*reference, frame, robot)) {
    // The fit's heading is the camera's alone, free of the offset the median mixes in.
    tracker_.correctHeading(*reference, -fix->camera.yaw());
    tracker_.correctLateral(*reference, robot, fix->lateral_sd);
    tracker_.correctAlong(*reference, robot, fix->along_sd);
    s.bearing = -fix->camera.yaw();
    s.parallax = robot;
    s.parallax_motion = fix->from_motion;
    place_confirmed_ = true;
    fixed_this_run_ = true;
    s.decide("taught", "parallax fix against node " + std::to_string(path_[*reference]) +
                           fmt(": %.2f m sideways, %.1f deg", robot.y(),
                               robot.yaw() * 180.0 / std::numbers::pi) +
                           (fix->from_motion ? " (structure from the robot's motion)" : ""));
  } else if (const auto b =
                 bearing_.estimate(images.back(), images_.get(map_.node(path_[*reference])))) {
    tracker_.correctHeading(*reference, b->bearing);
    s.bearing = b->bearing;
    s.decide("taught", fmt("bearing %.1f deg to node ", b->bearing * 180.0 / std::numbers::pi) +
                           std::to_string(path_[*reference]));
  } else {
    s.decide("taught", "dead reckoning from node " + std::to_string(path_[*reference]) +
                           " (its image gave no fix)");
  }
  return tracker_.propose(kTaughtWaypoints);
}

std::optional<PlannedPath> Navigator::planToGoal(NodeId here) {
  // The node whose image shares the photo's view best, where a path reaches it; else the
  // cheapest of the place's others (the photo's place seen from another traversal).
  if (auto path = planner_.plan(here, goal_); path || goal_place_.size() <= 1) return path;
  std::optional<PlannedPath> best;
  for (NodeId end : goal_place_) {
    auto path = planner_.plan(here, end);
    if (path && (!best || path->cost < best->cost)) best = std::move(path);
  }
  if (best && best->nodes.back() != goal_) goal_ = best->nodes.back();  // the photo stays
  return best;
}

std::optional<double> Navigator::photoTurn() const {
  const auto it = std::find(goal_place_.begin(), goal_place_.end(), goal_);
  if (it == goal_place_.end()) return std::nullopt;
  return goal_place_turns_[it - goal_place_.begin()];
}

std::optional<ParallaxFix> Navigator::parallaxFix(std::size_t reference, const Frame& frame,
                                                  Pose2& robot) {
  if (!options_.parallax_fix || path_.size() < 2) return std::nullopt;
  // The second view: the next node on the path where it was taught in the same traversal,
  // else the one before.
  const MapNode& a = map_.node(path_[reference]);
  if (!a.odometry) return std::nullopt;
  const MapNode* b = nullptr;
  for (const std::size_t k : {reference + 1, reference > 0 ? reference - 1 : path_.size()}) {
    if (k >= path_.size()) continue;
    const MapNode& n = map_.node(path_[k]);
    if (n.traversal == a.traversal && n.odometry) {
      b = &n;
      break;
    }
  }
  if (!b) return std::nullopt;
  // The camera as configured on the base: the map was taught with it there.
  const Pose2 mount(robot_.camera.offset.x(), robot_.camera.offset.y(),
                    robot_.camera.yaw_deg * std::numbers::pi / 180.0);
  // The landmarks depend only on the two map images: kept while the reference stays.
  if (!landmarks_ || landmarks_->first != std::make_pair(a.id, b->id)) {
    const Pose2 b_in_a = (*a.odometry * mount).relative(*b->odometry * mount);
    landmarks_.emplace(std::make_pair(a.id, b->id),
                       parallax_.landmarks(images_.get(a), images_.get(*b), b_in_a));
  }
  auto fix = parallax_.estimate(frame.image, landmarks_->second);
  if (!fix) {
    // Map images too far apart to share corners: the structure from the robot's own motion.
    if (const Frame* previous = motionPartner(frame, mount)) {
      const Pose2 moved = (previous->odometry * mount).relative(frame.odometry * mount);
      fix = parallax_.estimateFromMotion(previous->image, frame.image, moved, landmarks_->second,
                                         motion_evidence_);
    }
  }
  recent_.push_back(frame);
  if (recent_.size() > kMotionFrames) recent_.pop_front();
  if (fix) robot = mount * fix->camera * mount.inverse();
  return fix;
}

const Frame* Navigator::motionPartner(const Frame& frame, const Pose2& mount) const {
  const Pose2 camera = frame.odometry * mount;
  for (auto it = recent_.rbegin(); it != recent_.rend(); ++it) {
    const double apart = (it->odometry * mount).relative(camera).translation().norm();
    if (apart > kMaxMotionBaseline) return nullptr;  // farther back only gets farther
    if (apart >= parallax_.options().min_baseline) return &*it;
  }
  return nullptr;
}

bool Navigator::confirmArrival(const std::vector<cv::Mat>& context, NavigatorStep& s,
                               std::optional<double> model_distance) {
  if (!options_.arrival_evidence) return true;
  const cv::Mat goal = goal_image_.empty() ? images_.get(map_.node(goal_)) : goal_image_;
  const bool reached = arrival_.check(
      context.back(), goal,
      [&] {
        if (model_distance) return *model_distance;
        const GnmPrediction p = model_.predict(context, goal);
        checkPrediction(p);
        return static_cast<double>(p.distance);
      },
      s.arrival);
  s.decide("arrival", (reached ? "reached: " : "not reached: ") + s.arrival);
  return reached;
}

bool Navigator::verifyPlace(const cv::Mat& frame, Localization& loc) {
  if (!loc.relocalised) return false;
  std::vector<std::pair<NodeId, cv::Mat>> candidates;
  candidates.reserve(loc.scores.size());
  for (const auto& [id, d] : loc.scores) candidates.emplace_back(id, images_.get(map_.node(id)));
  const auto place = verifier_.verify(frame, candidates);
  if (!place || (loc.node == *place && !loc.lost)) return false;
  localizer_.setEstimate(*place);
  loc.node = place;
  loc.lost = false;
  for (const auto& [n, d] : loc.scores)
    if (n == *place) loc.distance = d;
  return true;
}

}  // namespace gnm
