#include "robots/drivers/tello_robot.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "robots/driver_registry.h"
namespace gnm {
namespace {

constexpr double kStatePollSeconds = 0.05;
constexpr double kRcRepeatFraction = 0.9;  // resend rc a little before each frame period ends
constexpr int kPortMax = 65535;

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

std::string secondsText(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}

}  // namespace

TelloRobot::TelloRobot(RobotConfig config) : HardwareRobot(std::move(config)) {
  const ConfigNode s = settings();
  const auto port = [&](const char* key, std::uint16_t fallback) {
    return static_cast<std::uint16_t>(s.integerOr(key, fallback, NumberRange::closed(1, kPortMax)));
  };
  address_ = s.stringOr("address", address_);
  command_port_ = port("command_port", command_port_);
  state_port_ = port("state_port", state_port_);
  video_port_ = port("video_port", video_port_);
  takeoff_ = s.booleanOr("takeoff", takeoff_);
  response_timeout_ = s.numberOr("response_timeout", response_timeout_, NumberRange::positive());
  link_timeout_ = s.numberOr("link_timeout", link_timeout_, NumberRange::positive());
  rc_max_ = s.integerOr("rc_max", rc_max_, NumberRange::closed(1, 100));
  min_battery_ = s.integerOr("min_battery", min_battery_, NumberRange::closed(0, 100));
  if (!UdpSocket::isIpv4(address_))
    s.fail("address",
           "the Tello's IPv4 address (192.168.10.1 on its own Wi-Fi), got '" + address_ + "'");
  if (s.has("camera")) {
    camera_settings_ = CameraSourceSettings::fromDriver(s, config_.file);
  } else {
    camera_settings_ = CameraSourceSettings::url(
        "udp://0.0.0.0:" + std::to_string(video_port_) + "?overrun_nonfatal=1&fifo_size=50000000",
        response_timeout_);
  }
}

TelloRobot::~TelloRobot() {
  shutdown();
  land();
  running_ = false;
  if (state_thread_.joinable()) state_thread_.join();
  if (command_socket_) {
    try {
      command_socket_->sendTo(address_, command_port_, "streamoff");
    } catch (const std::exception&) {
    }
  }
  camera_.reset();
}

std::string TelloRobot::rcFor(const VelocityCommand& cmd) const {
  const auto stick = [this](double value, double limit) {
    const long v = std::lround(std::clamp(value / limit, -1.0, 1.0) * rc_max_);
    return static_cast<int>(v);
  };
  const bool holonomic = config_.drive == DriveType::kHolonomic;
  char buf[64];
  std::snprintf(buf, sizeof buf, "rc %d %d 0 %d", holonomic ? stick(-cmd.vy, config_.max_v) : 0,
                stick(cmd.v, config_.max_v), stick(-cmd.w, config_.max_w));
  return buf;
}

int TelloRobot::battery() const {
  std::lock_guard lock(state_mutex_);
  return state_ ? state_->battery : -1;
}

void TelloRobot::request(const std::string& command) {
  std::lock_guard lock(command_mutex_);
  while (command_socket_->receive(0)) {
  }  // a late answer to an earlier command is not this one's
  command_socket_->sendTo(address_, command_port_, command);
  const double deadline = clock_.now() + response_timeout_;
  while (true) {
    const double left = deadline - clock_.now();
    const auto answer = left > 0 ? command_socket_->receive(left) : std::nullopt;
    if (!answer) {
      throw RobotFault("the Tello at " + address_ + ":" + std::to_string(command_port_) +
                       " did not answer '" + command + "' within " +
                       secondsText(response_timeout_) +
                       " s (is this computer on the Tello's Wi-Fi?)");
    }
    const std::string text = trim(answer->text);
    if (text == "ok") return;
    if (text.rfind("error", 0) == 0)
      throw RobotFault("the Tello answered '" + text + "' to '" + command + "'");
    // Anything else answers something we did not ask now; keep waiting for ours.
  }
}

void TelloRobot::sendRc(const std::string& rc) {
  if (!command_socket_) return;
  command_socket_->sendTo(address_, command_port_, rc);
  std::lock_guard lock(state_mutex_);
  last_rc_ = clock_.now();
}

void TelloRobot::start() {
  if (command_socket_) return;
  try {
    command_socket_ = std::make_unique<UdpSocket>("0.0.0.0", 0);
    state_socket_ = std::make_unique<UdpSocket>("0.0.0.0", state_port_);
  } catch (const std::runtime_error& e) {
    throw RobotFault(config_.name + ": " + e.what());
  }
  try {
    request("command");
    running_ = true;
    state_thread_ = std::thread([this] { stateLoop(); });
    request("streamon");
    camera_ = std::make_unique<CameraSource>(camera_settings_, config_.camera);
    camera_->start();
    const double deadline = clock_.now() + response_timeout_;
    while (battery() < 0 && clock_.now() < deadline && !faulted())
      clock_.sleepUntil(clock_.now() + kStatePollSeconds);
    if (battery() < 0)
      throw RobotFault("no state string from the Tello on UDP port " + std::to_string(state_port_) +
                       " within " + secondsText(response_timeout_) + " s");
    if (battery() < min_battery_)
      throw RobotFault("battery at " + std::to_string(battery()) + "%, under min_battery " +
                       std::to_string(min_battery_) + "%: not taking off");
    if (takeoff_) {
      flying_ = true;  // from here on, whatever happens ends with `land`
      request("takeoff");
    }
    sendRc("rc 0 0 0 0");
  } catch (const RobotFault& e) {
    fault(e.what());
    throw RobotFault(*faultReason());
  }
  startControl();
}

void TelloRobot::sendVelocity(const VelocityCommand& cmd) { sendRc(rcFor(cmd)); }

void TelloRobot::sendStop() {
  try {
    sendRc("rc 0 0 0 0");
  } catch (const std::exception& e) {
    spdlog::warn("{}: could not send rc 0 0 0 0: {}", config_.name, e.what());
  }
}

void TelloRobot::onControlTick(const VelocityCommand& held, double now) {
  double last;
  {
    std::lock_guard lock(state_mutex_);
    last = last_rc_;
  }
  if (now - last >= kRcRepeatFraction / config_.frame_rate) sendRc(rcFor(held));
}

void TelloRobot::onFault(const std::string& reason) { land(); }

void TelloRobot::land() {
  if (!flying_ || landed_.exchange(true)) return;
  try {
    request("land");
  } catch (const std::exception& e) {
    spdlog::warn("{}: land: {}", config_.name, e.what());
  }
}

void TelloRobot::stateLoop() {
  {
    std::lock_guard lock(state_mutex_);
    last_state_time_ = clock_.now();
  }
  while (running_) {
    const auto datagram = state_socket_->receive(kStatePollSeconds);
    const double now = clock_.now();
    if (!datagram) {
      double last;
      {
        std::lock_guard lock(state_mutex_);
        last = last_state_time_;
      }
      if (now - last > link_timeout_ && !faulted()) {
        fault("no state from the Tello for " + secondsText(now - last) + " s: the link is lost");
        return;
      }
      continue;
    }
    const auto s = TelloState::parse(datagram->text);
    if (!s) continue;
    Pose2 pose;
    {
      std::lock_guard lock(state_mutex_);
      const double dt = state_ ? now - last_integration_time_ : 0.0;
      if (!yaw0_deg_) yaw0_deg_ = s->yaw_deg;
      // Speeds are in the frame the Tello was powered on in (x forward, y right, yaw clockwise);
      // ours is x forward, y left, counter-clockwise, anchored where the driver started.
      const double yaw0 = *yaw0_deg_ * std::numbers::pi / 180.0;
      const double dx = s->vgx * kStateSpeedToMetres * dt;
      const double dy = -s->vgy * kStateSpeedToMetres * dt;
      const double c = std::cos(yaw0), sn = std::sin(yaw0);
      const double yaw = -(s->yaw_deg - *yaw0_deg_) * std::numbers::pi / 180.0;
      pose_ = Pose2(pose_.x() + c * dx - sn * dy, pose_.y() + sn * dx + c * dy, yaw);
      pose = pose_;
      state_ = *s;
      last_state_time_ = now;
      last_integration_time_ = now;
    }
    setOdometry(pose);
    if (flying_ && !landed_ && s->battery >= 0 && s->battery < min_battery_ && !faulted())
      fault("battery at " + std::to_string(s->battery) + "%, under min_battery " +
            std::to_string(min_battery_) + "%");
  }
}

void registerTelloDriver(DriverRegistry& registry) {
  DriverEntry entry;
  entry.summary = "a DJI Tello over its Wi-Fi SDK (UDP commands, state and video)";
  entry.keys = {"address", "command_port",     "state_port",   "video_port", "camera",
                "takeoff", "response_timeout", "link_timeout", "rc_max",     "min_battery"};
  entry.make = [](const RobotConfig& c) { return std::make_unique<TelloRobot>(c); };
  entry.validate = [entry](const RobotConfig& c) { validateByConstructing(entry, c); };
  registry.add("tello", std::move(entry));
}

}  // namespace gnm
