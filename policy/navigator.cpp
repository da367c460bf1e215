#include "policy/navigator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/errors.h"

namespace gnm {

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
      planner_(map),
      buffer_(model.contextLength() - 1, 1.0 / robot.frame_rate) {
  if (map.nodeCount() == 0) throw InputError("the map has no nodes to navigate over");
  if (!(options_.close_threshold > 0) || !(options_.goal_threshold > 0))
    throw std::invalid_argument("Navigator: close and goal thresholds must be > 0");
}

void Navigator::setGoal(NodeId goal) {
  map_.node(goal);  // InputError for an unknown node
  goal_ = goal;
  goal_image_.release();
  path_.clear();
  localizer_.setPath({});
}

GoalMatch Navigator::setGoalImage(const cv::Mat& image) {
  if (image.empty()) throw InputError("the goal image is empty");
  const GoalMatch match = localizer_.localizeImage(image);
  if (match.node < 0) throw InputError("the goal image could not be placed in the map");
  setGoal(match.node);
  goal_image_ = image;
  return match;
}

void Navigator::reset() {
  buffer_.clear();
  localizer_.reset();
  path_.clear();
  localizer_.setPath({});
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

NavigatorStep Navigator::step(const Frame& frame) {
  if (goal_ < 0) throw std::logic_error("Navigator::step before a goal was set");
  NavigatorStep s;
  buffer_.push(frame);
  const auto context = buffer_.context();
  if (!context) return s;
  s.ready = true;
  std::vector<cv::Mat> images;
  images.reserve(context->size());
  for (const Frame& f : *context) images.push_back(f.image);

  s.localization = localizer_.update(images);
  const Localization& loc = s.localization;
  if (!std::isfinite(loc.distance) && loc.node)
    throw ModelError("the model returned a non-finite distance while localising");
  if (loc.lost || !loc.node) {
    s.lost = true;
    return s;
  }
  const NodeId here = *loc.node;
  if (std::find(path_.begin(), path_.end(), here) == path_.end()) {
    const auto planned = planner_.plan(here, goal_);
    if (!planned) {
      s.no_path = true;
      return s;
    }
    path_ = planned->nodes;
    localizer_.setPath(path_);
    s.replanned = true;
  }
  std::size_t i = std::find(path_.begin(), path_.end(), here) - path_.begin();
  s.remaining = path_.size() - 1 - i;

  // At the goal node: done, unless the goal is an image to close in on.
  if (here == goal_ && goal_image_.empty() && loc.distance < options_.goal_threshold) {
    s.reached = true;
    s.subgoal = goal_;
    s.subgoal_distance = loc.distance;
    return s;
  }
  GnmPrediction p;
  if (here == goal_ && !goal_image_.empty()) {
    p = model_.predict(images, goal_image_);
    checkPrediction(p);
    s.subgoal_distance = p.distance;
    if (p.distance < options_.goal_threshold) {
      s.reached = true;
      return s;
    }
  } else {
    std::size_t target = i;
    if (loc.distance < options_.close_threshold && target + 1 < path_.size()) ++target;
    p = model_.predict(images, images_.get(map_.node(path_[target])));
    checkPrediction(p);
    if (p.distance < options_.close_threshold && target + 1 < path_.size()) {
      ++target;
      p = model_.predict(images, images_.get(map_.node(path_[target])));
      checkPrediction(p);
    }
    s.subgoal = path_[target];
    s.subgoal_distance = p.distance;
    if (path_[target] == goal_ && goal_image_.empty() && p.distance < options_.goal_threshold) {
      s.reached = true;
      return s;
    }
  }
  s.waypoints = toWaypoints(p);
  s.command = controller_.compute(s.waypoints, robot_);
  return s;
}

}  // namespace gnm
