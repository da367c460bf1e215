#include "robots/teleop/pure_pursuit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "robots/controllers/command_limits.h"

namespace gnm {

PurePursuit::PurePursuit(std::vector<Eigen::Vector2d> path, Params params)
    : path_(std::move(path)), p_(params) {
  if (path_.size() < 2) throw std::invalid_argument("PurePursuit: a path needs two points");
  cumulative_.assign(path_.size(), 0.0);
  for (std::size_t n = 1; n < path_.size(); ++n)
    cumulative_[n] = cumulative_[n - 1] + (path_[n] - path_[n - 1]).norm();
}

Eigen::Vector2d PurePursuit::pointAt(double s) const {
  if (s >= cumulative_.back()) return path_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const std::size_t n = std::max<std::size_t>(1, it - cumulative_.begin());
  const double len = cumulative_[n] - cumulative_[n - 1];
  const double t = len > 0 ? (s - cumulative_[n - 1]) / len : 0.0;
  return path_[n - 1] + t * (path_[n] - path_[n - 1]);
}

VelocityCommand PurePursuit::step(const Pose2& pose) {
  if (reached_) return VelocityCommand::zero();
  const Eigen::Vector2d here = pose.translation();
  // Closest point, searching forward from the current segment within a window, so that
  // progress never jumps back (or across a path that passes near itself).
  const double window = std::max(2.0, 3.0 * p_.lookahead);
  double best = 1e300;
  const double floor = progress_;
  const std::size_t from = segment_;
  for (std::size_t n = from; n + 1 < path_.size(); ++n) {
    if (cumulative_[n] > floor + window) break;
    const Eigen::Vector2d a = path_[n], b = path_[n + 1];
    const double len2 = (b - a).squaredNorm();
    const double t = len2 > 0 ? std::clamp((here - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
    const double d = (here - (a + t * (b - a))).squaredNorm();
    const double s = cumulative_[n] + t * std::sqrt(len2);
    if (d < best && s >= floor - 1e-9) {
      best = d;
      segment_ = n;
      progress_ = s;
    }
  }
  const double to_goal = (path_.back() - here).norm();
  if (to_goal < p_.goal_tolerance && progress_ >= length() - p_.lookahead - p_.goal_tolerance) {
    reached_ = true;
    return VelocityCommand::zero();
  }
  const Eigen::Vector2d target = pointAt(progress_ + p_.lookahead);
  const Eigen::Vector2d local = pose.inverse().transformPoint(target);
  const double bearing = std::atan2(local.y(), local.x());
  VelocityCommand cmd;
  if (p_.turn_in_place && std::abs(bearing) > kTurnInPlace) {
    cmd.w = std::copysign(p_.max_w, bearing);
    return cmd;
  }
  const double slowing = std::clamp(to_goal / (2.0 * p_.lookahead), 0.3, 1.0);  // near the end
  return arcCommand(pursuitCurvature(local.x(), local.y()), p_.speed * slowing, p_.max_curvature,
                    p_.max_w);
}

}  // namespace gnm
