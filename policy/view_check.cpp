#include "policy/view_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace gnm {
namespace {

double median(std::vector<double> v) {
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double wrapAngle(double a) { return std::remainder(a, 2.0 * 3.14159265358979323846); }

}  // namespace

std::string ViewComparison::str() const {
  char s[200];
  std::snprintf(s, sizeof s, "%d of %d matches agree (%d scaled), turn %.1f deg, scale %.2f%s",
                consistent, matches, scaled, yaw * 180.0 / 3.14159265358979323846, scale,
                !textured ? ", too little texture to judge" : (same_place ? ", same place" : ""));
  return s;
}

ViewCheck::ViewCheck(const FeatureMatcher& matcher, ViewCheckOptions options)
    : matcher_(matcher), options_(options) {}

ViewComparison ViewCheck::compare(const cv::Mat& current_bgr, const cv::Mat& target_bgr) const {
  return compare(matcher_.detect(current_bgr), matcher_.detect(target_bgr));
}

ViewComparison ViewCheck::compare(const ImageFeatures& current, const ImageFeatures& target) const {
  ViewComparison out;
  out.current_features = static_cast<int>(current.azimuths.size());
  out.target_features = static_cast<int>(target.azimuths.size());
  out.textured =
      out.current_features >= options_.min_features && out.target_features >= options_.min_features;
  const auto matches = matcher_.match(current, target);
  out.matches = static_cast<int>(matches.size());
  if (matches.empty()) return out;

  // The common turn: the median change of azimuth.
  std::vector<double> turns;
  turns.reserve(matches.size());
  for (const auto& [c, t] : matches)
    turns.push_back(wrapAngle(current.azimuths[c] - target.azimuths[t]));
  out.yaw = median(turns);

  // The common scale, over the matches that agree with the turn and lie off the horizon on the
  // same side in both views.
  auto logScale = [&](int c, int t, double& r) {
    const double ec = current.elevations[c], et = target.elevations[t];
    if (std::abs(ec) < options_.min_elevation || std::abs(et) < options_.min_elevation ||
        (ec > 0) != (et > 0))
      return false;
    r = std::log(std::tan(std::abs(ec)) / std::tan(std::abs(et)));
    return true;
  };
  std::vector<double> ratios;
  for (std::size_t k = 0; k < matches.size(); ++k) {
    if (std::abs(wrapAngle(turns[k] - out.yaw)) > options_.azimuth_tolerance) continue;
    double r = 0;
    if (logScale(matches[k].first, matches[k].second, r)) ratios.push_back(r);
  }
  const double log_scale = ratios.empty() ? 0.0 : median(ratios);
  out.scale = std::exp(log_scale);

  for (std::size_t k = 0; k < matches.size(); ++k) {
    if (std::abs(wrapAngle(turns[k] - out.yaw)) > options_.azimuth_tolerance) continue;
    double r = 0;
    if (logScale(matches[k].first, matches[k].second, r)) {
      if (std::abs(r - log_scale) > options_.log_scale_tolerance) continue;
      ++out.scaled;
    }
    ++out.consistent;
  }
  out.same_place = out.textured && out.consistent >= options_.min_consistent &&
                   out.scaled >= options_.min_scaled &&
                   std::abs(log_scale) <= options_.max_log_scale;
  return out;
}

}  // namespace gnm
