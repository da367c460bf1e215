#include "policy/parallax_pose.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

namespace gnm {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kMinRange = 0.2;    // m: points nearer than this to a camera are wrong
constexpr double kMinForward = 0.2;  // rays closer to sideways than this do not project
constexpr int kRansacIterations = 200;

Eigen::Vector3d toEigen(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }
}  // namespace

ParallaxPose::ParallaxPose(const FeatureMatcher& matcher, ParallaxPoseOptions options)
    : matcher_(matcher), options_(options) {}

std::optional<cv::Point3d> ParallaxPose::triangulate(const cv::Vec3d& ray_a, const cv::Vec3d& ray_b,
                                                     const Pose2& b_in_a) const {
  // Level camera frames (x right, y down, z forward): B's centre and rotation in A's.
  const double psi = b_in_a.yaw();
  const Eigen::Vector3d centre_b(-b_in_a.y(), 0.0, b_in_a.x());
  Eigen::Matrix3d rotation_b;
  rotation_b << std::cos(psi), 0, -std::sin(psi), 0, 1, 0, std::sin(psi), 0, std::cos(psi);
  const Eigen::Vector3d da = toEigen(ray_a), db = rotation_b * toEigen(ray_b);
  if (da.dot(db) > std::cos(options_.min_parallax_deg * kDeg)) return std::nullopt;
  // s da ~ centre_b + u db, least squares.
  Eigen::Matrix<double, 3, 2> m;
  m << da, -db;
  const Eigen::Vector2d su = m.colPivHouseholderQr().solve(centre_b);
  const double s = su.x(), u = su.y();
  if (!(s > kMinRange && u > kMinRange && s < options_.max_depth)) return std::nullopt;
  const Eigen::Vector3d pa = s * da, pb = centre_b + u * db;
  // The rays must nearly meet: their gap, seen from the nearer camera, under the tolerance.
  const double tolerance = options_.inlier_pixels * matcher_.pixelAngle();
  if ((pa - pb).norm() > tolerance * std::min(s, u)) return std::nullopt;
  const Eigen::Vector3d p = 0.5 * (pa + pb);
  return cv::Point3d(p.x(), p.y(), p.z());
}

namespace {
// Corners tracked from one image into another and back: a corner that does not come back to
// where it started is lost (ok 0).
void track(const cv::Mat& from, const std::vector<cv::Point2f>& at, const cv::Mat& to,
           std::vector<cv::Point2f>& out, std::vector<uchar>& ok) {
  std::vector<cv::Point2f> back;
  std::vector<uchar> ok_back;
  std::vector<float> err;
  const cv::Size window(11, 11);
  cv::calcOpticalFlowPyrLK(from, to, at, out, ok, err, window, 3);
  cv::calcOpticalFlowPyrLK(to, from, out, back, ok_back, err, window, 3);
  for (std::size_t k = 0; k < at.size(); ++k)
    ok[k] = ok[k] && ok_back[k] && cv::norm(back[k] - at[k]) < 0.5;
}
}  // namespace

ParallaxLandmarks ParallaxPose::landmarks(const cv::Mat& a, const cv::Mat& b,
                                          const Pose2& b_in_a) const {
  ParallaxLandmarks out;
  out.grey_a = matcher_.grey(a);
  std::vector<cv::Point2f> corners, in_b;
  std::vector<uchar> ok_b;
  cv::goodFeaturesToTrack(out.grey_a, corners, options_.corners, 0.005, 3.0);
  if (corners.empty()) return out;
  track(out.grey_a, corners, matcher_.grey(b), in_b, ok_b);
  for (std::size_t k = 0; k < corners.size(); ++k) {
    if (!ok_b[k]) continue;
    const auto p = triangulate(matcher_.ray(corners[k]), matcher_.ray(in_b[k]), b_in_a);
    if (!p) continue;
    out.corners.push_back(corners[k]);
    out.points.push_back(*p);
  }
  return out;
}

std::optional<ParallaxFix> ParallaxPose::estimate(const cv::Mat& current,
                                                  const ParallaxLandmarks& map) const {
  if (static_cast<int>(map.corners.size()) < options_.min_points) return std::nullopt;
  std::vector<cv::Point2f> in_c;
  std::vector<uchar> ok_c;
  track(map.grey_a, map.corners, matcher_.grey(current), in_c, ok_c);
  std::vector<cv::Point3d> points;
  std::vector<cv::Vec3d> rays;
  for (std::size_t k = 0; k < map.corners.size(); ++k) {
    if (!ok_c[k]) continue;
    points.push_back(map.points[k]);
    rays.push_back(matcher_.ray(in_c[k]));
  }
  return solve(points, rays);
}

std::optional<ParallaxFix> ParallaxPose::estimate(const cv::Mat& current, const cv::Mat& a,
                                                  const cv::Mat& b, const Pose2& b_in_a) const {
  return estimate(current, landmarks(a, b, b_in_a));
}

std::optional<ParallaxFix> ParallaxPose::solve(const std::vector<cv::Point3d>& points,
                                               const std::vector<cv::Vec3d>& rays) const {
  const double tolerance = options_.inlier_pixels * matcher_.pixelAngle();
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (rays[k][2] < kMinForward) continue;
    object.push_back(points[k]);
    image.emplace_back(rays[k][0] / rays[k][2], rays[k][1] / rays[k][2]);
  }
  if (static_cast<int>(object.size()) < options_.min_points) return std::nullopt;
  const cv::Matx33d identity = cv::Matx33d::eye();
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  if (!cv::solvePnPRansac(object, image, identity, cv::noArray(), rvec, tvec, false,
                          kRansacIterations, static_cast<float>(tolerance), 0.99, inliers,
                          cv::SOLVEPNP_EPNP))
    return std::nullopt;
  const int n = static_cast<int>(inliers.size());
  if (n < options_.min_points) return std::nullopt;
  std::vector<cv::Point3d> in_object;
  std::vector<cv::Point2d> in_image;
  for (int k : inliers) {
    in_object.push_back(object[k]);
    in_image.push_back(image[k]);
  }
  cv::solvePnPRefineLM(in_object, in_image, identity, cv::noArray(), rvec, tvec);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  const cv::Vec3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  // X_current = r X_a + t: the current camera's centre and forward axis in A's frame.
  const cv::Vec3d centre = -(r.t() * t);
  const cv::Vec3d forward = r.t() * cv::Vec3d(0, 0, 1);
  const Eigen::Vector2d planar(centre[2], -centre[0]);  // forward, left
  if (!planar.allFinite() || planar.norm() > options_.max_offset) return std::nullopt;

  // Sideways and heading uncertainty of the planar fit through the inliers (azimuths only),
  // at the pixel noise the tolerance allows.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  for (const cv::Point3d& p : in_object) {
    const Eigen::Vector2d d = Eigen::Vector2d(p.z, -p.x) - planar;
    if (d.x() < kMinRange) return std::nullopt;  // behind the camera
    const double d2 = d.squaredNorm();
    const Eigen::Vector3d j(-d.y() / d2, d.x() / d2, 1.0);
    normal += j * j.transpose();
  }
  const double sigma = 0.5 * tolerance;
  const Eigen::Matrix3d covariance = sigma * sigma * normal.inverse();
  if (!covariance.allFinite() || !(covariance(1, 1) > 0)) return std::nullopt;
  ParallaxFix fix;
  fix.camera = Pose2(planar.x(), planar.y(), std::atan2(-forward[0], forward[2]));
  fix.lateral_sd = std::sqrt(covariance(1, 1));
  fix.along_sd = std::sqrt(std::max(0.0, covariance(0, 0)));
  fix.yaw_sd = std::sqrt(std::max(0.0, covariance(2, 2)));
  fix.points = n;
  if (fix.lateral_sd > options_.max_lateral_sd) return std::nullopt;
  return fix;
}

}  // namespace gnm
