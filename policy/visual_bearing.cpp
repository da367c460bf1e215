#include "policy/visual_bearing.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace gnm {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kUpscale = 2.0;  // small frames (160x120) hold too few ORB patches otherwise
constexpr float kRatio = 0.8f;    // Lowe's ratio test
constexpr double kMaxAzimuthJump = 60.0 * kDeg;  // a match implying more is a mismatch
}  // namespace

VisualBearing::VisualBearing(const CameraConfig& camera, int min_matches)
    : camera_(camera),
      min_matches_(min_matches),
      orb_(cv::ORB::create(400, 1.2f, 4, 15, 0, 2, cv::ORB::HARRIS_SCORE, 15, 10)),
      matcher_(cv::NORM_HAMMING) {
  const double half_fov = camera_.fov_deg * kDeg / 2.0;
  focal_ = camera_.model == CameraModel::kPinhole ? (camera_.width / 2.0) / std::tan(half_fov)
                                                  : (camera_.width / 2.0) / half_fov;
}

double VisualBearing::azimuth(const cv::Point2f& pixel) const {
  const double u = pixel.x / kUpscale - camera_.width / 2.0;
  const double v = pixel.y / kUpscale - camera_.height / 2.0;
  if (camera_.model == CameraModel::kPinhole) return std::atan2(u, focal_);
  const double r = std::hypot(u, v);
  if (r < 1e-9) return 0.0;
  const double theta = r / focal_;  // equidistant: angle off the axis grows with the radius
  return std::atan2(std::sin(theta) * u / r, std::cos(theta));
}

std::optional<BearingEstimate> VisualBearing::estimate(const cv::Mat& current_bgr,
                                                       const cv::Mat& target_bgr) {
  auto prepare = [this](const cv::Mat& bgr) {
    cv::Mat grey, big;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    if (grey.cols != camera_.width || grey.rows != camera_.height)
      cv::resize(grey, grey, cv::Size(camera_.width, camera_.height), 0, 0, cv::INTER_AREA);
    cv::resize(grey, big, cv::Size(), kUpscale, kUpscale, cv::INTER_LINEAR);
    return big;
  };
  const cv::Mat a = prepare(current_bgr), b = prepare(target_bgr);
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  orb_->detectAndCompute(a, cv::noArray(), ka, da);
  orb_->detectAndCompute(b, cv::noArray(), kb, db);
  if (da.empty() || db.empty() || db.rows < 2) return std::nullopt;
  std::vector<std::vector<cv::DMatch>> knn;
  matcher_.knnMatch(da, db, knn, 2);
  std::vector<double> shifts;
  for (const auto& m : knn) {
    if (m.size() < 2 || m[0].distance >= kRatio * m[1].distance) continue;
    const double d = azimuth(kb[m[0].trainIdx].pt) - azimuth(ka[m[0].queryIdx].pt);  // see below
    if (std::abs(d) <= kMaxAzimuthJump) shifts.push_back(d);
  }
  if (static_cast<int>(shifts.size()) < min_matches_) return std::nullopt;
  auto mid = shifts.begin() + shifts.size() / 2;
  std::nth_element(shifts.begin(), mid, shifts.end());
  // azimuth() grows to the right. A feature at world angle phi (counter-clockwise) sits at
  // theta - phi in a camera facing theta, so target minus current is theta_t - theta_c: the turn
  // to the left that faces the target's heading.
  return BearingEstimate{*mid, static_cast<int>(shifts.size())};
}

}  // namespace gnm
