#include "policy/taught_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gnm {
namespace {
constexpr double kMinSegment = 1e-3;  // m: shorter segments carry no direction
constexpr long kSearchBehind = 5;     // nodes around the estimate searched when projecting
// A part of the path that runs more than this far from the way the robot faces is not where it
// is (rad): after an in-place turn the path passes the same point again, facing elsewhere.
constexpr double kMaxProjectionTurn = 1.5707963267948966;
constexpr long kSearchAhead = 8;
constexpr double kMinLocalisationSd = 0.05;  // m
constexpr double kStartLateralSd = 0.1;      // m: where the localiser first puts the robot
}  // namespace

TaughtPathTracker::TaughtPathTracker(const TopoMap& map, const RobotConfig& robot,
                                     TaughtPathOptions options)
    : map_(map),
      robot_(robot),
      options_(options),
      mount_variance_(options.mount_yaw_sd * options.mount_yaw_sd) {}

void TaughtPathTracker::resetSideways() {
  lateral_variance_ = kStartLateralSd * kStartLateralSd;
  lateral_mount_ = 0;
}

void TaughtPathTracker::driveSideways(double distance) {
  // A mount turn the heading does not know of moves the robot sideways by its residual per metre:
  // lateral' = lateral - distance * (mount - estimate).
  lateral_variance_ += -2 * distance * lateral_mount_ + distance * distance * mount_variance_ +
                       options_.lateral_drift * options_.lateral_drift * distance;
  lateral_mount_ -= distance * mount_variance_;
  if (options_.mount_yaw_sd > 0)
    mount_variance_ += options_.heading_drift * options_.heading_drift * distance;
}

void TaughtPathTracker::setPath(const std::vector<NodeId>& path) {
  // What the old path knew: the node the robot was nearest and its pose from there.
  std::optional<std::pair<NodeId, Pose2>> known;
  if (available_ && pose_ && last_estimate_ && !path.empty()) {
    const std::size_t near = nearestIndex(project(*last_estimate_));
    known.emplace(path_[near], nodes_[near].relative(*pose_));
  }
  const std::optional<Pose2> odometry = last_odometry_;
  const double variance = along_variance_;
  const double lateral = lateral_variance_;
  const double lateral_mount = lateral_mount_;
  const bool heading = heading_initialised_;
  const double since_fix = since_fix_;
  since_fix_ = std::numeric_limits<double>::infinity();
  path_ = path;
  carried_ = false;
  pose_.reset();
  last_odometry_.reset();
  last_estimate_.reset();
  heading_initialised_ = false;
  nodes_.assign(path.size(), Pose2());
  arc_.assign(path.size(), 0.0);
  speed_.assign(path.size(), robot_.max_v);
  before_first_ = 0;
  available_ = !path.empty();
  for (NodeId id : path) available_ = available_ && map_.node(id).odometry.has_value();
  if (!available_) return;
  if (const auto previous = map_.previousInTraversal(path.front())) {
    const MapNode& p = map_.node(*previous);
    if (p.odometry) before_first_ = p.odometry->distanceTo(*map_.node(path.front()).odometry);
  }
  // Where each node's image was taken, in the path's frame; nodes_ is the line replayed, which
  // differs from it only where a link joins a node that lies behind (below).
  Pose2 taken = nodes_.front();
  bool joining = false;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const MapNode& a = map_.node(path[k - 1]);
    const MapNode& b = map_.node(path[k]);
    // Across an edge to another traversal: the pose the link's images gave (map link), else
    // the two nodes taken to be one place.
    const bool same = a.traversal == b.traversal;
    Pose2 step;
    if (same) {
      step = a.odometry->relative(*b.odometry);
    } else if (const MapEdge* e = map_.findEdge(a.id, b.id); e && e->pose) {
      step = e->pose->to_in_from;
    }
    // A path that runs a traversal backwards faces away from its images: not replayable.
    if (same && step.translation().norm() > kMinSegment && step.x() < 0) {
      available_ = false;
      return;
    }
    taken = taken * step;
    nodes_[k] = taken;
    // A link to a node a little behind (the other traversal's node nearest this place was taken
    // before it): the line does not double back to it, which would leave the robot turning in
    // place toward a point behind it. It joins the other traversal here, sideways as measured,
    // and so for that traversal's next nodes while they are still behind.
    const Pose2 in_previous = nodes_[k - 1].relative(taken);
    joining = (!same || joining) && in_previous.x() < 0;
    if (joining)
      nodes_[k] =
          Pose2((nodes_[k - 1] * Pose2(0, in_previous.y(), 0)).translation().x(),
                (nodes_[k - 1] * Pose2(0, in_previous.y(), 0)).translation().y(), taken.yaw());
    const double length = (nodes_[k].translation() - nodes_[k - 1].translation()).norm();
    arc_[k] = arc_[k - 1] + length;
    const double dt = std::abs(b.time - a.time);
    if (same && dt > 1e-3 && length > kMinSegment) speed_[k] = std::min(robot_.max_v, length / dt);
  }
  if (known && odometry && carryOver(known->first, known->second)) {
    last_odometry_ = odometry;
    along_variance_ = variance;
    lateral_variance_ = lateral;
    lateral_mount_ = lateral_mount;
    heading_initialised_ = heading;
    since_fix_ = since_fix;
    carried_ = true;
  }
}

bool TaughtPathTracker::carryOver(NodeId node, const Pose2& from_node) {
  const MapNode& was = map_.node(node);
  std::optional<std::size_t> same_traversal;
  for (std::size_t k = 0; k < path_.size(); ++k) {
    if (path_[k] == node) {
      pose_ = nodes_[k] * from_node;
      last_estimate_ = k;
      return true;
    }
    if (!same_traversal && map_.node(path_[k]).traversal == was.traversal) same_traversal = k;
  }
  if (!same_traversal) return false;
  // Through the traversal's recorded odometry: the old node seen from the new one.
  const MapNode& anchor = map_.node(path_[*same_traversal]);
  pose_ = nodes_[*same_traversal] * anchor.odometry->relative(*was.odometry) * from_node;
  last_estimate_ = *same_traversal;
  return true;
}

double TaughtPathTracker::project(std::size_t near) const {
  if (nodes_.size() < 2 || !pose_)
    return arc_.empty() ? 0.0 : arc_[std::min(near, arc_.size() - 1)];
  const long n = static_cast<long>(nodes_.size());
  const long lo = std::max(1L, static_cast<long>(near) - kSearchBehind);
  const long hi = std::min(n - 1, static_cast<long>(near) + kSearchAhead);
  const Eigen::Vector2d p = pose_->translation();
  double best_arc = arc_[near], facing_arc = arc_[near];
  double best_d2 = std::numeric_limits<double>::infinity(), facing_d2 = best_d2;
  for (long k = lo; k <= hi; ++k) {
    const Eigen::Vector2d a = nodes_[k - 1].translation(), b = nodes_[k].translation();
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const bool directed = len2 > kMinSegment * kMinSegment;
    const double u = directed ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (a + u * ab - p).squaredNorm();
    const double arc = arc_[k - 1] + u * (arc_[k] - arc_[k - 1]);
    // A segment runs the way it points; a turn in place the way its start node faces.
    const double heading = directed ? std::atan2(ab.y(), ab.x()) : nodes_[k - 1].yaw();
    if (std::abs(wrapAngle(heading - pose_->yaw())) <= kMaxProjectionTurn && d2 < facing_d2) {
      facing_d2 = d2;
      facing_arc = arc;
    }
    if (d2 < best_d2) {
      best_d2 = d2;
      best_arc = arc;
    }
  }
  // The nearest part facing the robot's way; the nearest of all where none does.
  return std::isfinite(facing_d2) ? facing_arc : best_arc;
}

std::optional<double> TaughtPathTracker::turnToEndHeading() const {
  if (!available_ || !pose_ || nodes_.empty()) return std::nullopt;
  return wrapAngle(nodes_.back().yaw() - pose_->yaw());
}

Pose2 TaughtPathTracker::poseAt(double arc) const {
  if (arc <= 0 || nodes_.size() == 1) return nodes_.front();
  const auto it = std::lower_bound(arc_.begin(), arc_.end(), arc);
  if (it == arc_.end()) return nodes_.back();
  const std::size_t k = std::max<std::size_t>(1, static_cast<std::size_t>(it - arc_.begin()));
  const double len = arc_[k] - arc_[k - 1];
  const double u = len > kMinSegment ? std::clamp((arc - arc_[k - 1]) / len, 0.0, 1.0) : 1.0;
  const Eigen::Vector2d t = (1 - u) * nodes_[k - 1].translation() + u * nodes_[k].translation();
  const double yaw = nodes_[k - 1].yaw() + u * wrapAngle(nodes_[k].yaw() - nodes_[k - 1].yaw());
  return Pose2(t.x(), t.y(), yaw);
}

double TaughtPathTracker::speedAt(double arc) const {
  // The slowest taught segment within the next few metres, so the robot slows before a tight
  // place as the operator did, not in it.
  const double horizon = arc + 2.0 * robot_.max_v;
  double v = robot_.max_v;
  for (std::size_t k = 1; k < arc_.size(); ++k)
    if (arc_[k] > arc && arc_[k - 1] < horizon) v = std::min(v, speed_[k]);
  return std::max(v, options_.min_speed_fraction * robot_.max_v);
}

std::optional<std::size_t> TaughtPathTracker::predict(std::size_t estimate, const Pose2& odometry,
                                                      bool weak) {
  if (!available_) return std::nullopt;
  estimate = std::min(estimate, nodes_.size() - 1);
  if (!pose_) {
    pose_ = localisedAt(estimate);
    along_variance_ = localisationVariance(estimate);
    since_fix_ = std::numeric_limits<double>::infinity();
    resetSideways();
  } else {
    const Pose2 step = last_odometry_->relative(odometry);
    pose_ = *pose_ * step;
    along_variance_ +=
        options_.odometry_noise * options_.odometry_noise * step.translation().norm();
    since_fix_ += step.translation().norm();
    driveSideways(step.translation().norm());
    // Only a step forward corrects: the controller never drives the path backwards, so an
    // estimate that falls back is the localiser's noise or a look-alike (a kidnapped robot's
    // estimate leaves the path, and the path planned from it re-anchors). A weak estimate that
    // puts the robot behind its pose is a localiser that stood still while the robot drove (a
    // model blind through a moved camera scores the first node ahead nearest for metres).
    // The first estimate after a path was carried over is weighed whichever way it points: a
    // strong one far away is a robot that is not where odometry says (kidnapped, or a wrong
    // start), and it re-anchors.
    const bool forward = carried_ || estimate > *last_estimate_;
    const Pose2 measured = localisedAt(estimate);
    const Pose2 offset = measured.relative(*pose_);
    const double r = localisationVariance(estimate) * (weak ? options_.weak_variance_scale : 1.0);
    const double distance = offset.translation().norm();
    const bool outlier = distance > 3.0 * std::sqrt(along_variance_ + r);
    const bool fixed = since_fix_ < options_.fix_holds;
    // The same holds for a strong estimate whose node is ahead of the last one but whose place
    // is far behind the pose (the pose ran ahead of the estimates on odometry): re-anchoring
    // there would drive the path again, so only a carried-over path's first estimate may.
    const bool far_behind = !carried_ && distance > options_.reanchor_distance && offset.x() > 0;
    if (forward && !(weak && offset.x() > 0) && !(outlier && (fixed || far_behind))) {
      if (!weak && distance > options_.reanchor_distance && outlier) {
        pose_ = measured;
        along_variance_ = r;
        since_fix_ = std::numeric_limits<double>::infinity();
        resetSideways();
        heading_initialised_ = false;
      } else {
        const double gain = along_variance_ / (along_variance_ + r);
        pose_ = measured * Pose2(offset.x() * (1.0 - gain), offset.y(), offset.yaw());
        along_variance_ *= 1.0 - gain;
      }
    }
  }
  last_odometry_ = odometry;
  last_estimate_ = last_estimate_ && !carried_ ? std::max(estimate, *last_estimate_) : estimate;
  carried_ = false;
  return nearestIndex(project(*last_estimate_));
}

Pose2 TaughtPathTracker::localisedAt(std::size_t index) const {
  // The GNM learns distances to goals ahead only (training goals are later frames), so the node
  // it scores nearest is the first one ahead: the robot is between it and the one before.
  if (index > 0) return poseAt(0.5 * (arc_[index - 1] + arc_[index]));
  // The path starts at the estimate: halfway back to the node before it in its traversal, or
  // at the node itself where the traversal starts (the teach started there).
  return nodes_.front() * Pose2(-0.5 * before_first_, 0, 0);
}

double TaughtPathTracker::localisationVariance(std::size_t index) const {
  // Uniform over the segment before the node (for the path's first node, the one before it in
  // its traversal, else the one after), with a floor for the map's own odometry error.
  const double span = index > 0           ? arc_[index] - arc_[index - 1]
                      : before_first_ > 0 ? before_first_
                      : arc_.size() > 1   ? arc_[1]
                                          : 0.0;
  return span * span / 12.0 + kMinLocalisationSd * kMinLocalisationSd;
}

std::optional<std::size_t> TaughtPathTracker::deadReckon(const Pose2& odometry) {
  if (!available_ || !pose_ || !last_odometry_ || !last_estimate_) return std::nullopt;
  const Pose2 step = last_odometry_->relative(odometry);
  pose_ = *pose_ * step;
  along_variance_ += options_.odometry_noise * options_.odometry_noise * step.translation().norm();
  since_fix_ += step.translation().norm();
  driveSideways(step.translation().norm());
  last_odometry_ = odometry;
  last_estimate_ = nearestIndex(project(*last_estimate_));
  return last_estimate_;
}

std::size_t TaughtPathTracker::nearestIndex(double arc) const {
  std::size_t nearest = 0;
  for (std::size_t k = 1; k < arc_.size(); ++k)
    if (std::abs(arc_[k] - arc) < std::abs(arc_[nearest] - arc)) nearest = k;
  return nearest;
}

void TaughtPathTracker::correctHeading(std::size_t reference, double bearing) {
  if (!pose_ || reference >= nodes_.size() || !std::isfinite(bearing)) return;
  const double measured = nodes_[reference].yaw() - bearing - mount_yaw_;
  const double innovation = wrapAngle(measured - pose_->yaw());
  if (!heading_initialised_) {
    pose_ = Pose2(pose_->x(), pose_->y(), measured);
    heading_initialised_ = true;
    return;
  }
  if (std::abs(innovation) > options_.max_heading_innovation) return;
  pose_ = Pose2(pose_->x(), pose_->y(), pose_->yaw() + options_.heading_gain * innovation);
}

Eigen::Vector2d TaughtPathTracker::fixInnovation(std::size_t reference, const Pose2& robot) const {
  const Pose2 measured = nodes_[reference] * robot;
  // Along (x) and across (y) the path as it runs at the reference node.
  return nodes_[reference].rotation().transpose() * (measured.translation() - pose_->translation());
}

void TaughtPathTracker::correctLateral(std::size_t reference, const Pose2& robot,
                                       double lateral_sd) {
  if (!pose_ || reference >= nodes_.size() || !(lateral_sd > 0)) return;
  const Eigen::Vector2d left = nodes_[reference].rotation().col(1);
  const double innovation = fixInnovation(reference, robot).y();
  if (!std::isfinite(innovation) || std::abs(innovation) > options_.max_fix_innovation) return;
  const double s = lateral_variance_ + lateral_sd * lateral_sd;
  const double gain = lateral_variance_ / s, mount_gain = lateral_mount_ / s;
  const Eigen::Vector2d t = pose_->translation() + gain * innovation * left;
  pose_ = Pose2(t.x(), t.y(), pose_->yaw());
  if (options_.mount_yaw_sd > 0) {
    // Never beyond four prior deviations: a turn that large is a wrong map, not a knocked camera.
    const double bound = 4 * options_.mount_yaw_sd;
    const double before = mount_yaw_;
    mount_yaw_ = std::clamp(mount_yaw_ + mount_gain * innovation, -bound, bound);
    // The heading follows: it was the camera's turn taken for the body's.
    pose_ = Pose2(pose_->x(), pose_->y(), pose_->yaw() - (mount_yaw_ - before));
    mount_variance_ -= mount_gain * lateral_mount_;
  }
  lateral_mount_ *= 1.0 - gain;
  lateral_variance_ *= 1.0 - gain;
  since_fix_ = 0;
}

void TaughtPathTracker::correctAlong(std::size_t reference, const Pose2& robot, double along_sd) {
  if (!pose_ || reference >= nodes_.size() || !(along_sd > 0)) return;
  const Eigen::Vector2d forward = nodes_[reference].rotation().col(0);
  const double innovation = fixInnovation(reference, robot).x();
  const double s = along_variance_ + along_sd * along_sd;
  if (!std::isfinite(innovation) || (std::abs(innovation) > options_.max_fix_innovation &&
                                     std::abs(innovation) > 3 * std::sqrt(s)))
    return;
  const double gain = along_variance_ / s;
  const Eigen::Vector2d t = pose_->translation() + gain * innovation * forward;
  pose_ = Pose2(t.x(), t.y(), pose_->yaw());
  along_variance_ *= 1.0 - gain;
  since_fix_ = 0;
}

std::optional<TaughtPathStep> TaughtPathTracker::propose(std::size_t count) const {
  if (!available_ || !pose_ || !last_estimate_) return std::nullopt;
  TaughtPathStep out;
  const double a = project(*last_estimate_);
  out.remaining = std::max(0.0, arc_.back() - a);
  out.reference = nearestIndex(a);
  const double step = speedAt(a) / robot_.frame_rate;
  const double unit = robot_.metresPerWaypointUnit();
  // Off the line by `offset`: the waypoints take it out over lateral_return metres, not within
  // the controller's lookahead (a few centimetres at walking pace), which turns a sideways fix
  // into a weave at the turn-rate limit.
  const Pose2 here = poseAt(a);
  const Eigen::Vector2d left(-std::sin(here.yaw()), std::cos(here.yaw()));
  const double offset = left.dot(pose_->translation() - here.translation());
  const double lateral_return =
      robot_.drive == DriveType::kHolonomic
          ? std::min(options_.lateral_return, options_.holonomic_lateral_return)
          : options_.lateral_return;
  for (std::size_t m = 1; m <= count; ++m) {
    const double arc = std::min(a + m * step, arc_.back());
    Pose2 on_path = poseAt(arc);
    if (lateral_return > 0) {
      const double keep = std::max(0.0, 1.0 - (arc - a) / lateral_return);
      const Eigen::Vector2d side(-std::sin(on_path.yaw()), std::cos(on_path.yaw()));
      const Eigen::Vector2d t = on_path.translation() + keep * offset * side;
      on_path = Pose2(t.x(), t.y(), on_path.yaw());
    }
    const Pose2 target = pose_->relative(on_path);
    out.waypoints.push_back(
        {target.x() / unit, target.y() / unit, std::cos(target.yaw()), std::sin(target.yaw())});
  }
  return out;
}

}  // namespace gnm
