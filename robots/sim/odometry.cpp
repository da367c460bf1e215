#include "robots/sim/odometry.h"

#include <cmath>

#include "robots/sim/kinematics.h"

namespace gnm::sim {
namespace {
constexpr double kMoving = 1e-9;
}

WheelOdometry::WheelOdometry(const OdometryNoise& noise, std::uint64_t seed)
    : noise_(noise), rng_(mix64(seed ^ 0x0d0e7e11ULL)) {
  v_scale_ = 1.0 + noise_.scale_sigma * rng_.normal();
  w_scale_ = 1.0 + noise_.scale_sigma * rng_.normal();
  w_bias_ = noise_.yaw_bias_sigma * rng_.normal();
}

void WheelOdometry::integrate(double v, double vy, double w, double dt) {
  const bool moving = std::abs(v) > kMoving || std::abs(vy) > kMoving || std::abs(w) > kMoving;
  if (!moving) return;
  const double mv = v * v_scale_ + noise_.v_noise * rng_.normal();
  const double mvy = vy * v_scale_ + (vy != 0 ? noise_.v_noise * rng_.normal() : 0.0);
  const double mw = w * w_scale_ + w_bias_ + noise_.w_noise * rng_.normal();
  pose_ = integrateTwist(pose_, mv, mvy, mw, dt);
}

}  // namespace gnm::sim
