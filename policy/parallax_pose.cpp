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
Eigen::Matrix3d toEigen(const cv::Matx33d& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}

// A level camera frame (x right, y down, z forward) turned by a planar pose's yaw: the matrix
// that brings vectors of the turned frame into the first, and the turned frame's centre there.
cv::Matx33d levelRotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return cv::Matx33d(c, 0, -s, 0, 1, 0, s, 0, c);
}
cv::Vec3d levelCentre(const Pose2& pose) { return {-pose.y(), 0.0, pose.x()}; }

// Corners tracked from one image into another and back: a corner that does not come back to
// where it started is lost (ok 0).
void track(const cv::Mat& from, const std::vector<cv::Point2f>& at, const cv::Mat& to,
           std::vector<cv::Point2f>& out, std::vector<uchar>& ok) {
  if (at.empty()) {
    out.clear();
    ok.clear();
    return;
  }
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

ParallaxPose::ParallaxPose(const FeatureMatcher& matcher, ParallaxPoseOptions options)
    : matcher_(matcher), options_(options) {}

std::optional<cv::Point3d> ParallaxPose::triangulate(const cv::Vec3d& ray_a, const cv::Vec3d& ray_b,
                                                     const cv::Matx33d& rotation_b,
                                                     const cv::Vec3d& centre_b) const {
  const Eigen::Vector3d da = toEigen(ray_a), db = toEigen(rotation_b * ray_b);
  const Eigen::Vector3d centre = toEigen(centre_b);
  if (da.dot(db) > std::cos(options_.min_parallax_deg * kDeg)) return std::nullopt;
  // s da ~ centre_b + u db, least squares.
  Eigen::Matrix<double, 3, 2> m;
  m << da, -db;
  const Eigen::Vector2d su = m.colPivHouseholderQr().solve(centre);
  const double s = su.x(), u = su.y();
  if (!(s > kMinRange && u > kMinRange && s < options_.max_depth)) return std::nullopt;
  const Eigen::Vector3d pa = s * da, pb = centre + u * db;
  // The rays must nearly meet: their gap, seen from the nearer camera, under the tolerance.
  const double tolerance = options_.inlier_pixels * matcher_.pixelAngle();
  if ((pa - pb).norm() > tolerance * std::min(s, u)) return std::nullopt;
  const Eigen::Vector3d p = 0.5 * (pa + pb);
  return cv::Point3d(p.x(), p.y(), p.z());
}

ParallaxLandmarks ParallaxPose::landmarks(const cv::Mat& a, const cv::Mat& b,
                                          const Pose2& b_in_a) const {
  ParallaxLandmarks out;
  out.grey_a = matcher_.grey(a);
  cv::goodFeaturesToTrack(out.grey_a, out.detected, options_.corners, 0.005, 3.0);
  std::vector<cv::Point2f> in_b;
  std::vector<uchar> ok_b;
  track(out.grey_a, out.detected, matcher_.grey(b), in_b, ok_b);
  const cv::Matx33d rotation_b = levelRotation(b_in_a.yaw());
  const cv::Vec3d centre_b = levelCentre(b_in_a);
  for (std::size_t k = 0; k < out.detected.size(); ++k) {
    if (!ok_b[k]) continue;
    const auto p =
        triangulate(matcher_.ray(out.detected[k]), matcher_.ray(in_b[k]), rotation_b, centre_b);
    if (!p) continue;
    out.corners.push_back(out.detected[k]);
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

std::optional<cv::Vec3d> ParallaxPose::motionDirection(const std::vector<cv::Vec3d>& rays_previous,
                                                       const std::vector<cv::Vec3d>& rays_current,
                                                       const cv::Matx33d& rotation, double heading,
                                                       MotionEvidence& evidence) const {
  // Each feature's two rays and the baseline lie in one plane: direction . (r_p x R r_c) = 0.
  // In the frame whose z is the odometry's direction (`aligned`), the direction is the
  // camera's turn on its mount, the same for every pair: the least-squares direction over the
  // evidence, plus the prior's pull toward z, is the smallest eigenvector. This pair's
  // features that disagree with it are dropped and it is solved again.
  const Eigen::Matrix3d aligned = toEigen(levelRotation(heading)).transpose();
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t k = 0; k < rays_previous.size(); ++k)
    normals.push_back(aligned *
                      toEigen(rays_previous[k]).cross(toEigen(rotation * rays_current[k])));
  const double noise = matcher_.pixelAngle();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const double prior_weight = std::pow(noise / (options_.mount_prior_deg * kDeg), 2);
  const Eigen::Matrix3d prior = prior_weight * (Eigen::Matrix3d::Identity() - z * z.transpose());
  auto solve = [&](const Eigen::Matrix3d& information) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(information + prior);
    Eigen::Vector3d d = eigen.eigenvectors().col(0);
    return d.z() < 0 ? Eigen::Vector3d(-d) : d;
  };
  Eigen::Vector3d direction = solve(evidence.information);
  Eigen::Matrix3d pair = Eigen::Matrix3d::Zero();
  for (int pass = 0; pass < 3; ++pass) {
    pair.setZero();
    int n = 0;
    for (const Eigen::Vector3d& normal : normals) {
      // A feature's residual is about a pixel's angle when it agrees.
      if (std::abs(direction.dot(normal)) > options_.inlier_pixels * noise) continue;
      pair += normal * normal.transpose();
      ++n;
    }
    if (n < options_.min_points) return std::nullopt;
    direction = solve(evidence.information + pair);
  }
  if (std::acos(std::clamp(direction.z(), -1.0, 1.0)) > options_.max_motion_turn_deg * kDeg)
    return std::nullopt;
  evidence.information += pair;
  ++evidence.pairs;
  const Eigen::Vector3d d = aligned.transpose() * direction;
  return cv::Vec3d(d.x(), d.y(), d.z());
}

std::optional<ParallaxFix> ParallaxPose::estimateFromMotion(const cv::Mat& previous,
                                                            const cv::Mat& current,
                                                            const Pose2& current_in_previous,
                                                            const ParallaxLandmarks& map,
                                                            MotionEvidence& evidence) const {
  const double baseline = current_in_previous.translation().norm();
  // Driving forward only: the evidence's frame is the forward direction of travel.
  if (baseline < options_.min_baseline || current_in_previous.x() < 0.5 * baseline ||
      static_cast<int>(map.detected.size()) < options_.min_points)
    return std::nullopt;
  // A's corners into the previous frame, and from there into the current one: the step
  // between the robot's frames is short, so those tracks are the sharpest, and the two frames'
  // geometry rests on them.
  const cv::Mat grey_previous = matcher_.grey(previous);
  std::vector<cv::Point2f> in_p, in_c;
  std::vector<uchar> ok_p, ok_c;
  track(map.grey_a, map.detected, grey_previous, in_p, ok_p);
  std::vector<cv::Point2f> corners, from_p;
  for (std::size_t k = 0; k < map.detected.size(); ++k) {
    if (!ok_p[k]) continue;
    corners.push_back(map.detected[k]);
    from_p.push_back(in_p[k]);
  }
  track(grey_previous, from_p, matcher_.grey(current), in_c, ok_c);
  std::vector<cv::Vec3d> rays_a, rays_p, rays_c;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    if (!ok_c[k]) continue;
    rays_a.push_back(matcher_.ray(corners[k]));
    rays_p.push_back(matcher_.ray(from_p[k]));
    rays_c.push_back(matcher_.ray(in_c[k]));
  }
  if (static_cast<int>(rays_a.size()) < options_.min_points) return std::nullopt;
  // The current camera in the previous one's frame: the turn from odometry (a camera's small
  // tilt on its mount barely changes it), the direction from the frames.
  const cv::Matx33d rotation = levelRotation(current_in_previous.yaw());
  const double heading = std::atan2(current_in_previous.y(), current_in_previous.x());
  const auto direction = motionDirection(rays_p, rays_c, rotation, heading, evidence);
  if (!direction) return std::nullopt;
  const cv::Vec3d centre = baseline * *direction;
  std::vector<cv::Point3d> points;  // in the previous camera's frame
  std::vector<cv::Vec3d> rays;      // A's
  for (std::size_t k = 0; k < rays_a.size(); ++k) {
    if (const auto p = triangulate(rays_p[k], rays_c[k], rotation, centre)) {
      points.push_back(*p);
      rays.push_back(rays_a[k]);
    }
  }
  // A's camera in the previous frame's: X_a = r X_previous + t.
  const auto a = fit(points, rays);
  if (!a) return std::nullopt;
  const cv::Vec3d current_centre = a->rotation * centre + a->translation;
  const cv::Vec3d forward = a->rotation * (rotation * cv::Vec3d(0, 0, 1));
  const Eigen::Vector2d planar(current_centre[2], -current_centre[0]);  // forward, left
  if (!planar.allFinite() || planar.norm() > options_.max_offset) return std::nullopt;
  // A's own pose against the points is what is uncertain; the current camera, offset from A,
  // carries that and a turn's lever arm, and the baseline's scale error on the offset. A point
  // is only as sure as its depth: an error of one pixel in the short baseline's parallax (alpha)
  // moves it along its ray, which A, off that ray by an angle beta, sees as beta / alpha pixels.
  const cv::Vec3d a_centre = -(a->rotation.t() * a->translation);
  auto angle = [](const cv::Vec3d& u, const cv::Vec3d& v) {
    return std::acos(std::clamp(u.dot(v) / (cv::norm(u) * cv::norm(v)), -1.0, 1.0));
  };
  std::vector<cv::Point3d> in_a;
  std::vector<double> weights;
  for (const cv::Point3d& p : a->inliers) {
    const cv::Vec3d x(p.x, p.y, p.z);
    const cv::Vec3d q = a->rotation * x + a->translation;
    in_a.emplace_back(q[0], q[1], q[2]);
    const double ratio = angle(x - a_centre, x) / std::max(angle(x - centre, x), 1e-6);
    weights.push_back(1.0 / (1.0 + ratio * ratio));
  }
  const auto c = covariance(in_a, Eigen::Vector2d::Zero(), weights);
  if (!c) return std::nullopt;
  const double scale = options_.baseline_scale_sd * planar.norm();
  ParallaxFix fix;
  fix.camera = Pose2(planar.x(), planar.y(), std::atan2(-forward[0], forward[2]));
  fix.lateral_sd = std::sqrt((*c)(1, 1) + planar.x() * planar.x() * (*c)(2, 2) + scale * scale);
  fix.along_sd = std::sqrt((*c)(0, 0) + planar.y() * planar.y() * (*c)(2, 2) + scale * scale);
  fix.yaw_sd = std::sqrt((*c)(2, 2));
  fix.points = static_cast<int>(a->inliers.size());
  fix.from_motion = true;
  if (fix.lateral_sd > options_.max_lateral_sd) return std::nullopt;
  return fix;
}

std::optional<ParallaxPose::CameraFit> ParallaxPose::fit(const std::vector<cv::Point3d>& points,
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
  if (static_cast<int>(inliers.size()) < options_.min_points) return std::nullopt;
  CameraFit out;
  std::vector<cv::Point2d> in_image;
  for (int k : inliers) {
    out.inliers.push_back(object[k]);
    in_image.push_back(image[k]);
  }
  cv::solvePnPRefineLM(out.inliers, in_image, identity, cv::noArray(), rvec, tvec);
  cv::Rodrigues(rvec, out.rotation);
  out.translation = cv::Vec3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return out;
}

std::optional<Eigen::Matrix3d> ParallaxPose::covariance(const std::vector<cv::Point3d>& points,
                                                        const Eigen::Vector2d& centre,
                                                        const std::vector<double>& weights) const {
  // The azimuths' Jacobian in the camera's forward, left and yaw.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const cv::Point3d& p = points[k];
    const Eigen::Vector2d d = Eigen::Vector2d(p.z, -p.x) - centre;
    if (d.x() < kMinRange) return std::nullopt;  // behind the camera
    const double d2 = d.squaredNorm();
    const Eigen::Vector3d j(-d.y() / d2, d.x() / d2, 1.0);
    normal += (weights.empty() ? 1.0 : weights[k]) * j * j.transpose();
  }
  const double sigma = 0.5 * options_.inlier_pixels * matcher_.pixelAngle();
  const Eigen::Matrix3d c = sigma * sigma * normal.inverse();
  if (!c.allFinite() || !(c(1, 1) > 0)) return std::nullopt;
  return c;
}

std::optional<ParallaxFix> ParallaxPose::solve(const std::vector<cv::Point3d>& points,
                                               const std::vector<cv::Vec3d>& rays) const {
  const auto f = fit(points, rays);
  if (!f) return std::nullopt;
  // X_current = r X_a + t: the current camera's centre and forward axis in A's frame.
  const cv::Vec3d centre = -(f->rotation.t() * f->translation);
  const cv::Vec3d forward = f->rotation.t() * cv::Vec3d(0, 0, 1);
  const Eigen::Vector2d planar(centre[2], -centre[0]);  // forward, left
  if (!planar.allFinite() || planar.norm() > options_.max_offset) return std::nullopt;
  const auto c = covariance(f->inliers, planar);
  if (!c) return std::nullopt;
  ParallaxFix fix;
  fix.camera = Pose2(planar.x(), planar.y(), std::atan2(-forward[0], forward[2]));
  fix.lateral_sd = std::sqrt((*c)(1, 1));
  fix.along_sd = std::sqrt(std::max(0.0, (*c)(0, 0)));
  fix.yaw_sd = std::sqrt(std::max(0.0, (*c)(2, 2)));
  fix.points = static_cast<int>(f->inliers.size());
  if (fix.lateral_sd > options_.max_lateral_sd) return std::nullopt;
  return fix;
}

}  // namespace gnm
