#include "core/pose.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace gnm {

double wrapAngle(double radians) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(radians + std::numbers::pi, kTwoPi);
  if (wrapped < 0) wrapped += kTwoPi;
  return wrapped - std::numbers::pi;
}

Pose2 Pose2::fromMatrix(const Eigen::Matrix3d& m) {
  return Pose2(m(0, 2), m(1, 2), std::atan2(m(1, 0), m(0, 0)));
}

Eigen::Matrix2d Pose2::rotation() const { return Eigen::Rotation2Dd(yaw_).toRotationMatrix(); }

Eigen::Matrix3d Pose2::matrix() const {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() = rotation();
  m.topRightCorner<2, 1>() = t_;
  return m;
}

Pose2 Pose2::operator*(const Pose2& other) const {
  const Eigen::Vector2d t = t_ + rotation() * other.t_;
  return Pose2(t.x(), t.y(), yaw_ + other.yaw_);
}

Pose2 Pose2::inverse() const {
  const Eigen::Vector2d t = -(rotation().transpose() * t_);
  return Pose2(t.x(), t.y(), -yaw_);
}

Pose2 Pose2::relative(const Pose2& other) const { return inverse() * other; }

Eigen::Vector2d Pose2::transformPoint(const Eigen::Vector2d& p) const {
  return t_ + rotation() * p;
}

bool Pose2::isApprox(const Pose2& other, double tol) const {
  return (t_ - other.t_).norm() <= tol && std::abs(wrapAngle(yaw_ - other.yaw_)) <= tol;
}

std::string Pose2::str() const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.1f deg)", x(), y(), yaw_ * 180.0 / std::numbers::pi);
  return buf;
}

}  // namespace gnm
