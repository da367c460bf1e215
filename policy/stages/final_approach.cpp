#include "policy/stages/final_approach.h"

#include <cmath>
#include <numbers>

namespace gnm {

void FinalApproach::begin(double driven, double yaw, double heading_offset) {
  if (start_) return;
  start_ = driven;
  start_yaw_ = yaw;
  heading_offset_ = heading_offset;
}

FinalApproach::Proposal FinalApproach::propose(double driven, double yaw,
                                               const std::optional<ViewComparison>& view,
                                               std::optional<double> photo_turn) {
  Proposal p;
  const bool over = start_ && driven - *start_ > options_.max_metres;
  const double turned = yaw - start_yaw_;
  if (view && view->consistent >= options_.servo_consistent) {
    view_heading_ = yaw + view->yaw;
    // Forward one waypoint unit over the arc while aligned and the photo is ahead; a few
    // centimetres otherwise, which the controller turns to face. Aligned with the scene as big
    // as in the photo or bigger, and still not the same view: nothing left to try. (Backing up
    // was tried: near the goal the view check is noisy enough that more looks from about the
    // right place end in a "reached" a metre off.)
    const bool aligned = std::abs(view->yaw) < options_.aligned;
    p.give_up = aligned && view->scale >= 1.0;
    p.waypoints = arc(view->yaw, aligned && view->scale < 1.0 ? 1.0 : 0.05);
  } else if (view_heading_) {
    const double left = std::remainder(*view_heading_ - yaw, 2 * std::numbers::pi);
    if (std::abs(left) < options_.aligned)
      p.give_up = true;  // facing where the view said the photo faces, and it is not there
    else
      p.waypoints = arc(left, 0.05);
  } else if (!photo_turn || !std::isfinite(*photo_turn)) {
    p.give_up = view && view->matches >= options_.servo_matches;
  } else {
    const double left =
        std::remainder(*photo_turn + heading_offset_ - turned, 2 * std::numbers::pi);
    if (std::abs(left) < options_.aligned)
      p.give_up = true;
    else
      p.waypoints = arc(left, 0.05);
  }
  if (p.give_up) p.waypoints.clear();
  p.give_up = p.give_up || over;
  return p;
}

std::vector<NormalisedWaypoint> FinalApproach::arc(double yaw, double reach) const {
  std::vector<NormalisedWaypoint> out;
  for (std::size_t k = 1; k <= options_.waypoints; ++k) {
    const double share = static_cast<double>(k) / options_.waypoints;
    const double a = yaw * share, d = reach * share;
    out.push_back({d * std::cos(a), d * std::sin(a), std::cos(a), std::sin(a)});
  }
  return out;
}

}  // namespace gnm
