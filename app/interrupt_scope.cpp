#include "app/interrupt_scope.h"

#include <csignal>
#include <stdexcept>

namespace gnm::app {
namespace {

// A signal handler can reach only static storage: the flag of the one live scope.
std::atomic<bool> g_requested{false};
std::atomic<bool> g_scope_alive{false};

extern "C" void onInterrupt(int signal_number) {
  g_requested = true;
  if (signal_number == SIGINT) std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends at once
}

}  // namespace

InterruptScope::InterruptScope() {
  if (g_scope_alive.exchange(true)) throw std::logic_error("an interrupt scope is already live");
  g_requested = false;
  previous_interrupt_ = std::signal(SIGINT, onInterrupt);
  previous_terminate_ = std::signal(SIGTERM, onInterrupt);
}

InterruptScope::~InterruptScope() {
  std::signal(SIGINT, previous_interrupt_);
  std::signal(SIGTERM, previous_terminate_);
  g_scope_alive = false;
}

const std::atomic<bool>& InterruptScope::flag() const { return g_requested; }

}  // namespace gnm::app
