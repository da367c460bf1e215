#pragma once

#include <chrono>
#include <string>

#include "cli/command_context.h"
#include "policy/run_log.h"

namespace gnm::cli {

// The live view of a navigation run on stderr, for `navigate goal` and `mission run`: one
// rewritten status line on a terminal, else a line every few seconds of robot time; events as
// lines, or as JSON lines on stdout with --json.
class RunPrinter {
 public:
  RunPrinter(CommandContext& ctx, bool json);
  ~RunPrinter() { clear(); }
  RunPrinter(const RunPrinter&) = delete;
  RunPrinter& operator=(const RunPrinter&) = delete;

  void step(const RunLogStep& step);
  void event(const RunLogEvent& event);
  // Rubs out the status line, before other output.
  void clear();

 private:
  static constexpr double kPrintEvery = 5.0;  // robot seconds between status lines off a tty
  CommandContext& ctx_;
  bool json_, tty_;
  bool drawn_ = false, have_last_ = false;
  std::chrono::steady_clock::time_point last_;
  double rate_ = 0, next_print_ = 0;
};

}  // namespace gnm::cli
