#include "robots/controllers/command_limits.h"

#include <algorithm>
#include <cmath>

namespace gnm {
namespace {
double finiteOrZero(double v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

VelocityCommand clampCommand(const VelocityCommand& cmd, const RobotConfig& robot,
                             bool allow_reverse) {
  VelocityCommand out;
  const double max_v = std::max(0.0, robot.max_v), max_w = std::max(0.0, robot.max_w);
  out.v = std::clamp(finiteOrZero(cmd.v), allow_reverse ? -max_v : 0.0, max_v);
  out.w = std::clamp(finiteOrZero(cmd.w), -max_w, max_w);
  if (robot.drive == DriveType::kHolonomic) {
    out.vy = std::clamp(finiteOrZero(cmd.vy), -max_v, max_v);
    const double speed = std::hypot(out.v, out.vy);
    if (speed > max_v && speed > 0) {
      out.v *= max_v / speed;
      out.vy *= max_v / speed;
    }
  }
  return out;
}

bool withinLimits(const VelocityCommand& cmd, const RobotConfig& robot) {
  constexpr double kTol = 1e-9;
  if (!std::isfinite(cmd.v) || !std::isfinite(cmd.vy) || !std::isfinite(cmd.w)) return false;
  if (std::abs(cmd.w) > robot.max_w + kTol) return false;
  if (robot.drive == DriveType::kHolonomic) return std::hypot(cmd.v, cmd.vy) <= robot.max_v + kTol;
  return std::abs(cmd.v) <= robot.max_v + kTol && cmd.vy == 0.0;
}

double pursuitCurvature(double x, double y) { return 2.0 * y / std::max(1e-9, x * x + y * y); }

VelocityCommand arcCommand(double k, double speed, double k_max, double max_w) {
  k = std::clamp(k, -k_max, k_max);
  double v = speed;
  if (std::abs(k) > 0 && v * std::abs(k) > max_w) v = max_w / std::abs(k);
  VelocityCommand cmd;
  cmd.v = v;
  cmd.w = k * v;
  return cmd;
}

}  // namespace gnm
