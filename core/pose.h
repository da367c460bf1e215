#pragma once

#include <Eigen/Core>
#include <string>

namespace gnm {

// Wraps an angle to [-pi, pi).
double wrapAngle(double radians);

// A rigid transform in the plane (SE(2)): a translation and a heading. Conventions follow
// robotics practice: x forward, y left, yaw counter-clockwise from x. `a * b` applies b in a's frame.
class Pose2 {
 public:
  Pose2() = default;
  Pose2(double x, double y, double yaw) : t_(x, y), yaw_(wrapAngle(yaw)) {}
  static Pose2 fromMatrix(const Eigen::Matrix3d& m);

  double x() const { return t_.x(); }
  double y() const { return t_.y(); }
  double yaw() const { return yaw_; }
  const Eigen::Vector2d& translation() const { return t_; }
  Eigen::Matrix2d rotation() const;
  Eigen::Matrix3d matrix() const;

  Pose2 operator*(const Pose2& other) const;
  Pose2 inverse() const;
  // The pose of `other` expressed in this pose's frame: inverse() * other.
  Pose2 relative(const Pose2& other) const;
  Eigen::Vector2d transformPoint(const Eigen::Vector2d& p) const;

  double distanceTo(const Pose2& other) const { return (other.t_ - t_).norm(); }
  bool isApprox(const Pose2& other, double tol = 1e-9) const;
  std::string str() const;

 private:
  Eigen::Vector2d t_ = Eigen::Vector2d::Zero();
  double yaw_ = 0.0;
};

}  // namespace gnm
