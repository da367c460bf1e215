#pragma once

#include <optional>

#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

struct StartSearchOptions {
  // rad turned by odometry before the search gives up and the run goes on from the model's
  // guess (0: no search, the authors' recipe).
  double max_turn = 2 * 3.14159265358979323846;
  double turn_share = 0.5;  // of the robot's max_w
  // Steps at most, as a multiple of those the turn should take: odometry that does not see the
  // turn (a slipping base, a driver without yaw) must not keep the robot spinning.
  double step_allowance = 2.0;
};

// Stage "search" of the navigator: a robot put down anywhere, facing a way the map has no view
// of, does not drive on the model's guess of where it is. It turns in place, looking at each
// frame for one place of the map that shares its view, for at most one full turn. Robots that
// cannot turn in place (Ackermann) do not search.
class StartSearch {
 public:
  using Options = StartSearchOptions;
  explicit StartSearch(Options options = {}) : options_(options) {}

  bool possible(const RobotConfig& robot) const {
    return options_.max_turn > 0 && robot.drive != DriveType::kAckermann;
  }
  void begin(double yaw);  // the first step's odometry yaw
  void stop() { active_ = false; }
  void reset() { active_ = false; }
  bool active() const { return active_; }
  double turned() const { return turned_; }  // rad so far
  // The turn for this step, given the odometry yaw; nullopt (and the search over) once it has
  // turned max_turn.
  std::optional<VelocityCommand> turn(double yaw, const RobotConfig& robot);
  int steps() const { return steps_; }

 private:
  Options options_;
  bool active_ = false;
  double last_yaw_ = 0;
  double turned_ = 0;
  int steps_ = 0;
};

}  // namespace gnm
