#pragma once

// Ground truth of a simulated run, for scoring and for the scripted "human" teleoperator only.
// The navigator (policy/) must never include this header, nor anything under robots/sim/: it
// sees frames and odometry through robots/robot.h, as on hardware.

#include <cstddef>

#include "core/pose.h"
#include "robots/robot.h"

namespace gnm {

class GroundTruth {
 public:
  virtual ~GroundTruth() = default;
  // The base's true pose in the world frame (the world file's x, y; yaw from +x).
  virtual Pose2 truePose() const = 0;
  // The base's true body-frame velocity (v, vy, w) as it moves, damage included.
  virtual VelocityCommand trueVelocity() const = 0;
  // Seconds of simulated time since the robot was made.
  virtual double trueTime() const = 0;
  // Metres driven so far (true path length).
  virtual double distanceTravelled() const = 0;
  // Collisions so far (each contact counts once).
  virtual std::size_t collisionCount() const = 0;
  // Metres from the base's edge to the nearest obstacle (0 when touching).
  virtual double clearance() const = 0;
};

// The ground truth behind a robot, when it is simulated; nullptr for hardware.
inline GroundTruth* groundTruthOf(Robot& robot) { return dynamic_cast<GroundTruth*>(&robot); }
inline const GroundTruth* groundTruthOf(const Robot& robot) {
  return dynamic_cast<const GroundTruth*>(&robot);
}

}  // namespace gnm
