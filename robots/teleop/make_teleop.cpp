#include "robots/teleop/make_teleop.h"

#include <spdlog/spdlog.h>

#include <cstdio>

#include "core/errors.h"
#include "robots/sim/ground_truth.h"
#include "robots/teleop/joystick_teleop.h"
#include "robots/teleop/keyboard_teleop.h"
#include "robots/teleop/path_teleop.h"

namespace gnm {

std::unique_ptr<TeleopSource> makeTeleop(const std::string& spec, Robot& robot) {
  const RobotConfig& config = robot.config();
  GroundTruth* truth = groundTruthOf(robot);
  if (spec == "keyboard") {
    auto k = std::make_unique<KeyboardTeleop>(config);
    if (truth)
      k->setStatus([truth] {
        char buf[160];
        const Pose2 p = truth->truePose();
        std::snprintf(buf, sizeof(buf),
                      "sim: true x %.2f y %.2f yaw %+.0f deg   clearance %.2f m   collisions %zu",
                      p.x(), p.y(), p.yaw() * 57.29577951308232, truth->clearance(),
                      truth->collisionCount());
        return std::string(buf);
      });
    return k;
  }
  if (spec == "joystick" || spec.rfind("joystick:", 0) == 0) {
    JoystickTeleop::Options o;
    if (spec.size() > 9) o.device = spec.substr(9);
    return std::make_unique<JoystickTeleop>(config, o);
  }
  if (spec.rfind("path:", 0) == 0 && spec.size() > 5) {
    const TeleopPath path = TeleopPath::load(spec.substr(5));
    PathTeleop::PoseSource pose;
    if (truth) {
      pose = [truth] { return truth->truePose(); };
    } else {
      spdlog::warn(
          "path teleop on a robot without ground truth: following the waypoints in the "
          "odometry frame");
      pose = [&robot] { return robot.odometry(); };
    }
    return std::make_unique<PathTeleop>(path, config, pose);
  }
  throw InputError("--teleop '" + spec + "': expected keyboard | joystick[:DEVICE] | path:FILE");
}

}  // namespace gnm
