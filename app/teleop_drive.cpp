#include "app/teleop_drive.h"

#include <stdexcept>

namespace gnm::app {
namespace {
constexpr double kFrameWait = 1.0;  // s a call waits for a frame before the hooks are asked again
}  // namespace

std::string driveByTeleop(Robot& robot, TeleopSource& teleop, const TeleopDriveHooks& hooks) {
  double last_frame_time = robot.clock().now();
  while (true) {
    if (hooks.before_frame)
      if (auto why = hooks.before_frame()) return *why;
    const auto frame = robot.nextFrame(kFrameWait);
    if (!frame) {
      if (hooks.no_frame_limit > 0 && robot.clock().now() - last_frame_time > hooks.no_frame_limit)
        throw std::runtime_error("no camera frame from " + robot.config().name + " for " +
                                 std::to_string(hooks.no_frame_limit) + " s");
      continue;
    }
    last_frame_time = frame->stamp;
    const std::vector<RobotEvent> events = robot.pollEvents();
    if (hooks.on_events) hooks.on_events(events);
    if (hooks.on_frame)
      if (auto why = hooks.on_frame(*frame)) return *why;
    const auto command = teleop.next(*frame);
    if (!command) return "the teleop ended";
    robot.command(*command);
    if (hooks.after_command) hooks.after_command(*frame);
  }
}

}  // namespace gnm::app
