#include "robots/teleop/joystick_teleop.h"

#include <fcntl.h>
#include <linux/joystick.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "core/errors.h"
#include "robots/teleop/make_teleop.h"

namespace gnm {
namespace {
constexpr double kAxisMax = 32767.0;
constexpr int kMaxControls = 64;
}  // namespace

JoystickTeleop::JoystickTeleop(const RobotConfig& robot, Options options)
    : robot_(robot), o_(std::move(options)), axes_(kMaxControls, 0), buttons_(kMaxControls, false) {
  fd_ = open(o_.device.c_str(), O_RDONLY | O_NONBLOCK);
  if (fd_ < 0)
    throw InputError("joystick '" + o_.device + "' cannot be opened: " + std::strerror(errno) +
                     " (is a joystick connected? `ls /dev/input/js*` lists them; give another "
                     "with --teleop joystick:DEVICE)");
}

JoystickTeleop::~JoystickTeleop() {
  if (fd_ >= 0) close(fd_);
}

void JoystickTeleop::drain() {
  js_event e{};
  for (;;) {
    const ssize_t n = read(fd_, &e, sizeof(e));
    if (n == static_cast<ssize_t>(sizeof(e))) {
      const int type = e.type & ~JS_EVENT_INIT;
      if (e.number >= kMaxControls) continue;
      if (type == JS_EVENT_AXIS) axes_[e.number] = e.value;
      if (type == JS_EVENT_BUTTON) buttons_[e.number] = e.value != 0;
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
    if (n < 0) {
      spdlog::error("joystick '{}': {} (stopping)", o_.device, std::strerror(errno));
      gone_ = true;
    }
    return;  // n == 0: no more (a file), or a short read
  }
}

double JoystickTeleop::axis(int index) const {
  if (index < 0 || index >= kMaxControls) return 0.0;
  const double a = std::clamp(axes_[index] / kAxisMax, -1.0, 1.0);
  if (std::abs(a) < o_.deadzone) return 0.0;
  // Rescale so that output starts at 0 just outside the dead zone.
  return std::copysign((std::abs(a) - o_.deadzone) / (1.0 - o_.deadzone), a);
}

bool JoystickTeleop::deadmanHeld() const {
  return o_.deadman_button >= 0 && o_.deadman_button < kMaxControls && buttons_[o_.deadman_button];
}

std::optional<VelocityCommand> JoystickTeleop::next(const Frame&) {
  drain();
  if (gone_) return std::nullopt;
  if (o_.quit_button >= 0 && o_.quit_button < kMaxControls && buttons_[o_.quit_button])
    return std::nullopt;
  if (!deadmanHeld()) return VelocityCommand::zero();
  VelocityCommand c;
  c.v = -axis(o_.axis_v) * robot_.max_v;
  c.w = -axis(o_.axis_w) * robot_.max_w;
  if (robot_.drive == DriveType::kHolonomic) c.vy = -axis(o_.axis_vy) * robot_.max_v;
  return c;
}

void registerJoystickTeleop(TeleopRegistry& registry) {
  TeleopEntry entry;
  entry.usage = "joystick[:DEVICE]";
  entry.argument = TeleopEntry::Argument::kOptional;
  entry.make = [](const std::string& device, Robot& robot) -> std::unique_ptr<TeleopSource> {
    JoystickTeleop::Options options;
    if (!device.empty()) options.device = device;
    return std::make_unique<JoystickTeleop>(robot.config(), options);
  };
  registry.add("joystick", std::move(entry));
}

}  // namespace gnm
