#include "robots/teleop/keyboard_teleop.h"

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/errors.h"
#include "core/terminal_image.h"
#include "robots/sim/ground_truth.h"
#include "robots/teleop/make_teleop.h"

namespace gnm {
namespace {

// The one terminal in raw mode, restorable from a signal handler: only async-signal-safe calls
// (tcsetattr, write) happen on that path.
struct RawTerminal {
  std::atomic<bool> active{false};
  int in_fd = 0, out_fd = 1;
  termios saved{};
  std::atomic<bool> interrupted{false};
  struct sigaction old_int {
  }, old_term{}, old_hup{}, old_quit{};
};
RawTerminal g_term;
const char kEnter[] = "\x1b[?1049h\x1b[?25l\x1b[2J";
const char kLeave[] = "\x1b[0m\x1b[?25h\x1b[?1049l";

void restoreTerminal() {
  if (!g_term.active.exchange(false)) return;
  tcsetattr(g_term.in_fd, TCSAFLUSH, &g_term.saved);
  ssize_t ignored = write(g_term.out_fd, kLeave, sizeof(kLeave) - 1);
  (void)ignored;
}

void onTerminate(int sig) {
  restoreTerminal();
  signal(sig, SIG_DFL);
  raise(sig);
}

void onInterrupt(int sig) {
  // First Ctrl-C: ask the teleop to quit (the caller stops the robot and saves). Second: leave.
  if (g_term.interrupted.exchange(true)) onTerminate(sig);
}

void restoreSignals() {
  sigaction(SIGINT, &g_term.old_int, nullptr);
  sigaction(SIGTERM, &g_term.old_term, nullptr);
  sigaction(SIGHUP, &g_term.old_hup, nullptr);
  sigaction(SIGQUIT, &g_term.old_quit, nullptr);
}

void enterRaw(int in_fd, int out_fd) {
  if (g_term.active) throw std::logic_error("KeyboardTeleop: one keyboard teleop at a time");
  termios t{};
  if (tcgetattr(in_fd, &t) != 0)
    throw InputError("keyboard teleop: cannot read the terminal's settings");
  g_term.saved = t;
  g_term.in_fd = in_fd;
  g_term.out_fd = out_fd;
  g_term.interrupted = false;
  t.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);  // ISIG stays: Ctrl-C still signals
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | ICRNL);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (tcsetattr(in_fd, TCSAFLUSH, &t) != 0)
    throw InputError("keyboard teleop: cannot set the terminal to raw mode");
  g_term.active = true;
  static bool registered = false;
  if (!registered) {
    std::atexit(restoreTerminal);
    registered = true;
  }
  struct sigaction sa {};
  sa.sa_handler = onTerminate;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, &g_term.old_term);
  sigaction(SIGHUP, &sa, &g_term.old_hup);
  sigaction(SIGQUIT, &sa, &g_term.old_quit);
  sa.sa_handler = onInterrupt;
  sigaction(SIGINT, &sa, &g_term.old_int);
  ssize_t ignored = write(out_fd, kEnter, sizeof(kEnter) - 1);
  (void)ignored;
}

void writeAll(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = write(fd, s.data() + done, s.size() - done);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

KeyDecoder::Key KeyDecoder::feed(unsigned char c) {
  if (state_ == 1) {
    state_ = (c == '[' || c == 'O') ? 2 : 0;
    return Key::kNone;
  }
  if (state_ == 2) {
    state_ = 0;
    switch (c) {
      case 'A':
        return Key::kForward;
      case 'B':
        return Key::kBack;
      case 'C':
        return Key::kRight;
      case 'D':
        return Key::kLeft;
      default:
        return Key::kNone;
    }
  }
  switch (c) {
    case 0x1b:
      state_ = 1;
      return Key::kNone;
    case 'w':
    case 'W':
      return Key::kForward;
    case 's':
    case 'S':
      return Key::kBack;
    case 'a':
    case 'A':
      return Key::kLeft;
    case 'd':
    case 'D':
      return Key::kRight;
    case ' ':
      return Key::kStop;
    case 'q':
    case 'Q':
    case 0x03:  // Ctrl-C when the terminal does not signal
      return Key::kQuit;
    default:
      return Key::kNone;
  }
}

KeyboardTeleop::KeyboardTeleop(const RobotConfig& robot, Options options)
    : robot_(robot), o_(options) {
  if (!isatty(o_.in_fd))
    throw InputError(
        "keyboard teleop needs a terminal on standard input (use --teleop path:FILE "
        "or joystick when running without one)");
  if (o_.v_step <= 0) o_.v_step = robot_.max_v / 4;
  if (o_.w_step <= 0) o_.w_step = robot_.max_w / 4;
  enterRaw(o_.in_fd, o_.out_fd);
}

KeyboardTeleop::~KeyboardTeleop() {
  restoreTerminal();
  restoreSignals();
}

void KeyboardTeleop::apply(KeyDecoder::Key key) {
  using Key = KeyDecoder::Key;
  auto stepTo = [](double v, double step, double lim) {
    return std::clamp(std::round((v + step) / std::abs(step)) * std::abs(step), -lim, lim);
  };
  switch (key) {
    case Key::kForward:
      cmd_.v = stepTo(cmd_.v, o_.v_step, robot_.max_v);
      break;
    case Key::kBack:
      cmd_.v = stepTo(cmd_.v, -o_.v_step, robot_.max_v);
      break;
    case Key::kLeft:
      cmd_.w = stepTo(cmd_.w, o_.w_step, robot_.max_w);
      break;
    case Key::kRight:
      cmd_.w = stepTo(cmd_.w, -o_.w_step, robot_.max_w);
      break;
    case Key::kStop:
      cmd_ = VelocityCommand::zero();
      break;
    case Key::kQuit:
      quit_ = true;
      break;
    case Key::kNone:
      break;
  }
}

void KeyboardTeleop::draw(const Frame& f) {
  const TerminalSize ts = terminalSize(o_.out_fd).value_or(TerminalSize{});
  std::string out = "\x1b[H";
  if (o_.preview && !f.image.empty())
    out += halfBlockImage(f.image, ts.cols, std::max(1, ts.rows - 4));
  char line[256];
  std::snprintf(
      line, sizeof(line),
      "\x1b[0m\x1b[K v %+.2f m/s  w %+.2f rad/s   odom x %.2f y %.2f yaw %+.0f deg   t %.1f s\n",
      cmd_.v, cmd_.w, f.odometry.x(), f.odometry.y(), f.odometry.yaw() * 180 / M_PI, f.stamp);
  out += line;
  out += "\x1b[K ";
  if (status_) out += status_();
  out += "\n\x1b[K arrows/WASD: speed and turn   space: stop   q: quit\x1b[J";
  writeAll(o_.out_fd, out);
}

std::optional<VelocityCommand> KeyboardTeleop::next(const Frame& latest) {
  unsigned char buf[64];
  pollfd p{o_.in_fd, POLLIN, 0};
  while (poll(&p, 1, 0) > 0 && (p.revents & POLLIN)) {
    const ssize_t n = read(o_.in_fd, buf, sizeof(buf));
    if (n <= 0) break;
    for (ssize_t k = 0; k < n; ++k) apply(decoder_.feed(buf[k]));
  }
  if (g_term.interrupted) quit_ = true;
  if (quit_) return std::nullopt;
  draw(latest);
  return cmd_;
}

void registerKeyboardTeleop(TeleopRegistry& registry) {
  TeleopEntry entry;
  entry.usage = "keyboard";
  entry.make = [](const std::string&, Robot& robot) -> std::unique_ptr<TeleopSource> {
    auto keyboard = std::make_unique<KeyboardTeleop>(robot.config());
    // In the simulator the status line shows the true pose, to steer a recording by.
    if (GroundTruth* truth = groundTruthOf(robot))
      keyboard->setStatus([truth] {
        char buf[160];
        const Pose2 p = truth->truePose();
        std::snprintf(buf, sizeof(buf),
                      "sim: true x %.2f y %.2f yaw %+.0f deg   clearance %.2f m   collisions %zu",
                      p.x(), p.y(), p.yaw() * 57.29577951308232, truth->clearance(),
                      truth->collisionCount());
        return std::string(buf);
      });
    return keyboard;
  };
  registry.add("keyboard", std::move(entry));
}

}  // namespace gnm
