#pragma once

#include <cstdint>

#include "core/pose.h"
#include "robots/sim/rng.h"

namespace gnm::sim {

// How wrong simulated wheel odometry is. Per run, a scale error on speed and on yaw rate and a
// yaw-rate bias are drawn once from the seed (drift); per physics step, white noise is added to
// both. Nothing accumulates while the base stands still, as with real encoders.
struct OdometryNoise {
  double scale_sigma = 0.01;      // relative speed / yaw-rate scale error (1 sigma)
  double yaw_bias_sigma = 0.003;  // rad/s yaw-rate bias while moving (1 sigma)
  double v_noise = 0.005;         // m/s per step (1 sigma), while moving
  double w_noise = 0.005;         // rad/s per step (1 sigma), while moving
  static OdometryNoise none() { return {0, 0, 0, 0}; }
};

// Dead reckoning from measured body velocities, starting at the identity (the pose where the
// robot was started), as a wheel-odometry driver reports it.
class WheelOdometry {
 public:
  WheelOdometry(const OdometryNoise& noise, std::uint64_t seed);
  void integrate(double v, double vy, double w, double dt);
  const Pose2& pose() const { return pose_; }
  void reset() { pose_ = Pose2(); }

 private:
  OdometryNoise noise_;
  Rng rng_;
  double v_scale_, w_scale_, w_bias_;
  Pose2 pose_;
};

}  // namespace gnm::sim
