#include "policy/feature_matcher.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gnm {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kUpscale = 2.0;
constexpr float kRatio = 0.8f;  // Lowe's ratio test
}  // namespace

FeatureMatcher::FeatureMatcher(const CameraConfig& camera)
    : camera_(camera),
      cos_pitch_(std::cos(camera.pitch_deg * kDeg)),
      sin_pitch_(std::sin(camera.pitch_deg * kDeg)),
      orb_(cv::ORB::create(400, 1.2f, 4, 15, 0, 2, cv::ORB::HARRIS_SCORE, 15, 10)) {
  const double half_fov = camera_.fov_deg * kDeg / 2.0;
  focal_ = camera_.model == CameraModel::kPinhole ? (camera_.width / 2.0) / std::tan(half_fov)
                                                  : (camera_.width / 2.0) / half_fov;
}

cv::Vec3d FeatureMatcher::ray(const cv::Point2f& pixel) const {
  // OpenCV puts pixel i's centre at i: the optical centre is at (width - 1) / 2.
  const double u = pixel.x + 0.5 - camera_.width / 2.0;
  const double v = pixel.y + 0.5 - camera_.height / 2.0;
  // The ray: right, down, along the axis.
  double right = u, down = v, along = focal_;
  if (camera_.model == CameraModel::kFisheye) {
    const double r = std::hypot(u, v);
    const double theta = r / focal_;  // equidistant: the angle off the axis grows with the radius
    const double s = r > 1e-9 ? std::sin(theta) / r : 1.0 / focal_;
    right = s * u;
    down = s * v;
    along = std::cos(theta);
  }
  // A camera pitched down by p: its axis points forward by cos p and down by sin p.
  const cv::Vec3d level(right, down * cos_pitch_ + along * sin_pitch_,
                        along * cos_pitch_ - down * sin_pitch_);
  return level / cv::norm(level);
}

cv::Mat FeatureMatcher::grey(const cv::Mat& image) const {
  cv::Mat g;
  if (image.channels() == 3)
    cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  else
    g = image;
  if (g.cols != camera_.width || g.rows != camera_.height)
    cv::resize(g, g, cv::Size(camera_.width, camera_.height), 0, 0, cv::INTER_AREA);
  return g;
}

ImageFeatures FeatureMatcher::detect(const cv::Mat& bgr) const {
  cv::Mat big;
  cv::resize(grey(bgr), big, cv::Size(), kUpscale, kUpscale, cv::INTER_LINEAR);
  std::vector<cv::KeyPoint> keypoints;
  ImageFeatures out;
  orb_->detectAndCompute(big, cv::noArray(), keypoints, out.descriptors);
  out.azimuths.reserve(keypoints.size());
  out.elevations.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) {
    // Back to the camera's pixels: resizing maps pixel centres, (x + 0.5) / scale - 0.5.
    const float s = static_cast<float>(1.0 / kUpscale);
    const cv::Vec3d r = ray({(k.pt.x + 0.5f) * s - 0.5f, (k.pt.y + 0.5f) * s - 0.5f});
    out.azimuths.push_back(-std::atan2(r[0], r[2]));
    out.elevations.push_back(-std::atan2(r[1], std::hypot(r[0], r[2])));
  }
  return out;
}

std::vector<std::pair<int, int>> FeatureMatcher::match(const ImageFeatures& a,
                                                       const ImageFeatures& b) const {
  std::vector<std::pair<int, int>> out;
  if (a.descriptors.empty() || b.descriptors.rows < 2) return out;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(a.descriptors, b.descriptors, knn, 2);
  for (const auto& m : knn)
    if (m.size() == 2 && m[0].distance < kRatio * m[1].distance)
      out.emplace_back(m[0].queryIdx, m[0].trainIdx);
  return out;
}

}  // namespace gnm
