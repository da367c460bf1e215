#pragma once

#include <functional>
#include <optional>
#include <string>

#include "robots/robot_config.h"
#include "robots/teleop.h"

namespace gnm {

// Keys of a terminal, decoded from its byte stream (arrows arrive as ESC [ A .. D or, in
// application mode, ESC O A .. D).
class KeyDecoder {
 public:
  enum class Key { kNone, kForward, kBack, kLeft, kRight, kStop, kQuit };
  // Feeds one byte; returns the key it completes (kNone while inside an escape sequence, or
  // for a byte that means nothing here).
  Key feed(unsigned char c);

 private:
  int state_ = 0;  // 0 plain, 1 after ESC, 2 after ESC [ or ESC O
};

// Drives from the terminal: arrows or W/A/S/D step the speed (v_step) and the turn rate
// (w_step) up and down, space stops, q quits (as does Ctrl-C). The command is held between
// keys and clipped to the robot's max_v and max_w. Each call redraws a live preview of the
// newest frame in truecolor half blocks with the speed, the odometry pose and a status line.
//
// The terminal is put in raw mode (no echo, no line buffering) while the teleop lives, on the
// alternate screen, and restored on every way out: destruction, exit(), Ctrl-C, and the
// termination signals (SIGTERM, SIGHUP, SIGQUIT), which are then re-raised.
class KeyboardTeleop : public TeleopSource {
 public:
  struct Options {
    int in_fd = 0;
    int out_fd = 1;
    bool preview = true;
    double v_step = 0;  // m/s per key press; 0: max_v / 4
    double w_step = 0;  // rad/s per key press; 0: max_w / 4
  };

  // Throws InputError when `in_fd` is not a terminal.
  KeyboardTeleop(const RobotConfig& robot, Options options);
  explicit KeyboardTeleop(const RobotConfig& robot) : KeyboardTeleop(robot, Options{}) {}
  ~KeyboardTeleop() override;
  KeyboardTeleop(const KeyboardTeleop&) = delete;
  KeyboardTeleop& operator=(const KeyboardTeleop&) = delete;

  std::optional<VelocityCommand> next(const Frame& latest) override;
  // Extra text for the status line, called each frame (e.g. the simulator's true pose).
  void setStatus(std::function<std::string()> status) { status_ = std::move(status); }

 private:
  void apply(KeyDecoder::Key key);
  void draw(const Frame& frame);

  RobotConfig robot_;
  Options o_;
  KeyDecoder decoder_;
  VelocityCommand cmd_;
  bool quit_ = false;
  std::function<std::string()> status_;
};

}  // namespace gnm
