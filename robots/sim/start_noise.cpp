#include "robots/sim/start_noise.h"

#include <numbers>

#include "core/errors.h"
#include "robots/robot_factory.h"

namespace gnm::sim {

std::unique_ptr<Robot> makeRobotNear(const RobotConfig& robot, SimOptions& options,
                                     const Pose2& centre, const StartNoise& noise, Rng& rng,
                                     int draws) {
  const double yaw_sd = noise.yaw_deg * std::numbers::pi / 180.0;
  for (int k = 0;; ++k) {
    options.start = k + 1 < draws ? Pose2(centre.x() + noise.position * rng.normal(),
                                          centre.y() + noise.position * rng.normal(),
                                          centre.yaw() + yaw_sd * rng.normal())
                                  : centre;
    try {
      return makeRobot(robot, &options);
    } catch (const InputError&) {
      if (k + 1 >= draws) throw;
    }
  }
}

}  // namespace gnm::sim
