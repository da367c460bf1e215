#pragma once

#include <string>

#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

// The limits a navigation run keeps, whatever the driver.
struct SafetyOptions {
  // A frame is late when none came within this many frame periods (k / frame_rate): the robot
  // is stopped until frames come again; after no_frames_give_up seconds without one the run ends.
  double late_frame_periods = 3.0;
  double no_frames_give_up = 5.0;
  // Model failures (a throw, NaN or infinity) stop the robot each time; this many in a row end
  // the run.
  int model_failures_give_up = 3;
  // Lost (no node under the localiser's threshold, or no path to the goal) this many steps in a
  // row: recover with a motion the drive allows (turn in place: differential, holonomic; back up
  // slowly: ackermann) for recovery_steps steps; still lost after that: give up.
  int lost_steps = 8;
  int recovery_steps = 24;
  double recovery_fraction = 0.25;  // of max_w (turning) or max_v (backing up)
  // Robot-clock seconds from the first frame; 0: no limit.
  double time_limit = 0.0;
  // A collision event ends the run (the robot is stopped first).
  bool stop_on_collision = true;
};

// The bookkeeping behind the safety rules of a run: counters and the recovery state machine.
// It decides; the run loop stops and commands the robot.
class SafetyMonitor {
 public:
  enum class Mode { kDriving, kRecovering, kGiveUp };

  SafetyMonitor(const RobotConfig& robot, const SafetyOptions& options);

  // How long to wait for a frame before calling it late (seconds of robot time).
  double frameTimeout() const;
  // A frame arrived (t: robot clock) or did not; true when frames have been missing so long that
  // the run must end.
  void frameArrived(double t);
  bool framesGivenUp(double now) const;

  // A model failure; true when there were too many in a row. modelOk() resets the count.
  bool modelFailed();
  void modelOk() { model_failures_ = 0; }
  int modelFailures() const { return model_failures_; }

  // After a localisation: lost or not. Returns the mode for this step.
  Mode localised(bool lost);
  Mode mode() const { return mode_; }
  int lostSteps() const { return lost_; }
  // The recovery motion for this robot's drive.
  VelocityCommand recoveryCommand() const;
  static const char* recoveryName(DriveType drive);

  bool timeUp(double now) const;
  void startClock(double t) {
    t0_ = t;
    last_frame_ = t;
  }
  double elapsed(double now) const { return now - t0_; }

 private:
  RobotConfig robot_;
  SafetyOptions options_;
  double t0_ = 0, last_frame_ = 0;
  int model_failures_ = 0;
  int lost_ = 0;
  int recovering_ = 0;
  Mode mode_ = Mode::kDriving;
};

}  // namespace gnm
