#include "robots/drivers/process_robot.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/text.h"
#include "robots/driver_registry.h"
#include "robots/drivers/camera_image.h"

namespace gnm {
namespace {

namespace fs = std::filesystem;

constexpr int kProtocolVersion = 1;
constexpr std::size_t kQuotedLineLimit = 60;  // characters of a bad line quoted in an error

std::string quoted(const std::string& line) {
  return "'" + (line.size() > kQuotedLineLimit ? line.substr(0, kQuotedLineLimit) + "..." : line) +
         "'";
}

std::string restOf(std::istringstream& in) {
  std::string rest;
  std::getline(in >> std::ws, rest);
  return rest;
}

}  // namespace

ProcessRobot::ProcessRobot(RobotConfig config) : HardwareRobot(std::move(config)) {
  const ConfigNode s = settings();
  folder_ = config_.file.empty() ? fs::current_path().string()
                                 : fs::absolute(config_.file).parent_path().string();
  std::string program = s.string("command");
  if (program.find('/') != std::string::npos && fs::path(program).is_relative())
    program = (fs::path(folder_) / program).string();
  argv_.push_back(program);
  if (s.has("args"))
    for (const auto& a : s.strings("args")) argv_.push_back(a);
  startup_timeout_ = s.numberOr("startup_timeout", startup_timeout_, NumberRange::positive());
  if (s.has("camera")) camera_settings_ = CameraSourceSettings::fromDriver(s, config_.file);
}

ProcessRobot::~ProcessRobot() {
  shutdown();
  closing_ = true;
  if (child_) {
    child_->writeLine("quit");
    if (faulted())
      child_->terminate(kFaultQuitGrace, kFaultQuitGrace);
    else
      child_->terminate(kQuitGrace);
  }
  if (reader_.joinable()) reader_.join();
  camera_.reset();
}

void ProcessRobot::start() {
  if (child_) return;
  try {
    child_ = std::make_unique<ChildProcess>(argv_, folder_);
  } catch (const InputError& e) {
    throw InputError(config_.file + ": driver.command: " + e.what());
  }
  reader_ = std::thread([this] { readLoop(); });
  child_->writeLine("hello " + std::to_string(kProtocolVersion) + " " + config_.name + " " +
                    std::to_string(config_.frame_rate));
  {
    std::unique_lock lock(ready_mutex_);
    ready_cv_.wait_for(lock, std::chrono::duration<double>(startup_timeout_),
                       [this] { return ready_ || reader_done_ || faulted(); });
  }
  if (const auto why = faultReason()) throw RobotFault(*why);
  if (!ready_) {
    fault("the bridge (" + argv_[0] + ") sent no `health ok` within " +
          std::to_string(startup_timeout_).substr(0, 4) + " s");
    throw RobotFault(*faultReason());
  }
  if (camera_settings_) camera_ = startCamera(*camera_settings_);
  startControl();
}

void ProcessRobot::readLoop() {
  std::size_t number = 0;
  while (auto line = child_->readLine()) {
    ++number;
    try {
      // The bridge's bytes go into logs, events and events.jsonl: control characters (a
      // terminal escape, NUL) and bytes that are not UTF-8 become '?' here, once.
      handleLine(printable(*line), number);
    } catch (const std::exception& e) {
      fault(std::string("bridge: ") + e.what());
    }
    if (faulted()) break;
  }
  if (!closing_ && !faulted()) {
    const auto how = child_->waitExit(kQuitGrace);
    fault("the bridge (" + argv_[0] + ") " + (how ? *how : "closed its stdout"));
  }
  {
    std::lock_guard lock(ready_mutex_);
    reader_done_ = true;
  }
  ready_cv_.notify_all();
}

void ProcessRobot::handleLine(const std::string& line, std::size_t number) {
  std::istringstream in(line);
  std::string word;
  if (!(in >> word) || word[0] == '#') return;
  const auto bad = [&](const std::string& why) {
    fault("the bridge's line " + std::to_string(number) + " " + quoted(line) + " " + why);
  };
  if (word == "health") {
    const std::string status = restOf(in);
    if (status == "ok") {
      {
        std::lock_guard lock(ready_mutex_);
        ready_ = true;
      }
      ready_cv_.notify_all();
    } else {
      fault("the bridge reports: " + (status.empty() ? "unhealthy" : status));
    }
  } else if (word == "odom") {
    double t, x, y, yaw;
    std::string extra;
    if (!(in >> t >> x >> y >> yaw) || (in >> extra)) return bad("is not `odom <t> <x> <y> <yaw>`");
    setOdometry(Pose2(x, y, yaw));
  } else if (word == "frame") {
    const std::string path = resolvePath(restOf(in));
    const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (raw.empty()) return bad("names no readable image (" + path + ")");
    if (camera_) return;  // the configured camera wins; a bridge's frames are then ignored
    bridge_frames_.publish(toCameraImage(raw, config_.camera), clock_.now());
  } else if (word == "event") {
    std::string kind;
    in >> kind;
    const std::string message = restOf(in);
    if (kind == "collision") {
      addEvent(RobotEvent::Kind::kCollision,
               "collision" + (message.empty() ? std::string() : ": " + message));
    } else if (kind == "fault") {
      fault("the bridge reports a fault: " + (message.empty() ? "(no message)" : message));
    } else if (kind == "info") {
      addEvent(RobotEvent::Kind::kInfo, message);
    } else {
      bad("is not `event collision|fault|info <message>`");
    }
  } else if (word == "log") {
    spdlog::info("bridge: {}", restOf(in));
  } else {
    bad("is not in the protocol (health, odom, frame, event, log)");
  }
}

std::string ProcessRobot::resolvePath(const std::string& path) const {
  const fs::path p(path);
  return p.is_relative() ? (fs::path(folder_) / p).string() : path;
}

void ProcessRobot::sendVelocity(const VelocityCommand& cmd) {
  if (!child_) return;
  char line[128];
  std::snprintf(line, sizeof line, "cmd %.4f %.4f %.4f", cmd.v, cmd.vy, cmd.w);
  if (!child_->writeLine(line)) throw RobotFault("the bridge (" + argv_[0] + ") stopped reading");
}

void ProcessRobot::sendStop() {
  if (child_) child_->writeLine("stop");
}

void registerProcessDriver(DriverRegistry& registry) {
  DriverEntry entry;
  entry.summary = "a bridge program of yours, spoken to over stdin/stdout";
  entry.keys = {"command", "args", "startup_timeout", "camera"};
  entry.make = [](const RobotConfig& c) { return std::make_unique<ProcessRobot>(c); };
  entry.validate = [entry](const RobotConfig& c) { validateByConstructing(entry, c); };
  registry.add("process", std::move(entry));
}

}  // namespace gnm
