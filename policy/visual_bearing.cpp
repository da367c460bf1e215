#include "policy/visual_bearing.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gnm {
namespace {
constexpr double kMaxAzimuthJump = 60.0 * 3.14159265358979323846 / 180.0;  // more: a mismatch
}  // namespace

VisualBearing::VisualBearing(const CameraConfig& camera, int min_matches)
    : matcher_(camera), min_matches_(min_matches) {}

std::optional<BearingEstimate> VisualBearing::estimate(const cv::Mat& current_bgr,
                                                       const cv::Mat& target_bgr) const {
  return estimate(matcher_.detect(current_bgr), matcher_.detect(target_bgr));
}

std::optional<BearingEstimate> VisualBearing::estimate(const ImageFeatures& current,
                                                       const ImageFeatures& target) const {
  std::vector<double> shifts;
  for (const auto& [c, t] : matcher_.match(current, target)) {
    // A feature at world angle phi (counter-clockwise) sits at phi - theta in a camera facing
    // theta, so current minus target is theta_t - theta_c: the turn to the left that faces the
    // target's heading.
    const double d = current.azimuths[c] - target.azimuths[t];
    if (std::abs(d) <= kMaxAzimuthJump) shifts.push_back(d);
  }
  if (static_cast<int>(shifts.size()) < min_matches_) return std::nullopt;
  auto mid = shifts.begin() + shifts.size() / 2;
  std::nth_element(shifts.begin(), mid, shifts.end());
  return BearingEstimate{*mid, static_cast<int>(shifts.size())};
}

}  // namespace gnm
