#pragma once

#include <atomic>

namespace gnm::app {

// Ctrl-C and SIGTERM (a service manager, `kill`) while a robot moves. The first sets a flag the
// robot loop polls, so that the robot is stopped and files are finished in order; a second
// Ctrl-C ends the process at once. The previous handlers come back when the scope ends. One
// scope at a time (a signal handler has one flag to set); a second while one lives is a
// std::logic_error.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  bool requested() const { return flag().load(); }
  // For loops that poll a flag themselves (NavigationRunOptions::interrupt).
  const std::atomic<bool>& flag() const;

 private:
  void (*previous_interrupt_)(int);
  void (*previous_terminate_)(int);
};

}  // namespace gnm::app
