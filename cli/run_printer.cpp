#include "cli/run_printer.h"

#include <unistd.h>

#include <cstdio>

#include "app/run_status.h"

namespace gnm::cli {

RunPrinter::RunPrinter(CommandContext& ctx, bool json) : ctx_(ctx), json_(json), tty_(isatty(2)) {}

void RunPrinter::step(const RunLogStep& s) {
  const auto now = std::chrono::steady_clock::now();
  if (have_last_) {
    const double dt = std::chrono::duration<double>(now - last_).count();
    if (dt > 0) rate_ = rate_ == 0 ? 1.0 / dt : 0.8 * rate_ + 0.2 / dt;
  }
  have_last_ = true;
  last_ = now;
  const std::string line = app::statusLine(s, rate_);
  if (tty_) {
    std::fprintf(stderr, "\r\x1b[K%s", line.c_str());
    drawn_ = true;
  } else if (s.t >= next_print_) {
    std::fprintf(stderr, "%s\n", line.c_str());
    next_print_ = s.t + kPrintEvery;
  }
}

void RunPrinter::event(const RunLogEvent& e) {
  if (json_) {
    ctx_.out << app::eventJsonLine(e) << "\n" << std::flush;
    return;
  }
  if (e.kind == "plan") return;
  clear();
  std::fprintf(stderr, "t %.1f s: %s: %s\n", e.t, e.kind.c_str(), e.message.c_str());
}

void RunPrinter::clear() {
  if (drawn_) std::fprintf(stderr, "\r\x1b[K");
  drawn_ = false;
}

}  // namespace gnm::cli
