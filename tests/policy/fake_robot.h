#pragma once

// Test doubles for the navigator and its safety rules (unit tests only): a Robot that walks a
// line of fake places (see tests/mapping/fake_distance_model.h) one place per frame while it is
// commanded forward, on a manual clock; and a NavigatorModel over the fake distances whose
// waypoints point straight ahead, with switches for failures.
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

#include "policy/navigator_model.h"
#include "robots/robot.h"
#include "tests/mapping/fake_distance_model.h"

namespace gnm::test {

class ManualClock : public Clock {
 public:
  double now() const override { return t; }
  void sleepUntil(double until) override { t = std::max(t, until); }
  double t = 0;
};

class FakeRobot : public Robot {
 public:
  FakeRobot(RobotConfig config, std::vector<Place> places)
      : config_(std::move(config)), places_(std::move(places)) {}

  const RobotConfig& config() const override { return config_; }
  void start() override { started = true; }
  std::optional<Frame> nextFrame(double timeout_s) override {
    if (fault_at_frame >= 0 && static_cast<long>(frames_sent) == fault_at_frame) {
      stop();  // as a driver does before it gives up
      events_.push_back({RobotEvent::Kind::kFault, clock_.t, "bridge exited"});
      throw RobotFault("the bridge exited");
    }
    if (!frames_on || (frames_until >= 0 && static_cast<long>(frames_sent) >= frames_until)) {
      clock_.t += timeout_s;
      return std::nullopt;
    }
    clock_.t += 1.0 / config_.frame_rate;
    if (last.v > 1e-9 && position + 1 < places_.size()) ++position;
    if (last.v < -1e-9 && position > 0) --position;
    Frame f;
    f.image = placeImage(places_[position]);
    f.stamp = clock_.t;
    f.sequence = frames_sent++;
    f.odometry = Pose2(places_[position].x, places_[position].y, 0);
    if (collide_at_frame >= 0 && static_cast<long>(frames_sent) == collide_at_frame)
      events_.push_back({RobotEvent::Kind::kCollision, clock_.t, "bumped a wall"});
    return f;
  }
  void command(const VelocityCommand& cmd) override {
    last = cmd;
    commands.push_back(cmd);
    calls.push_back('c');
  }
  Pose2 odometry() override { return Pose2(places_[position].x, places_[position].y, 0); }
  void stop() override {
    last = VelocityCommand::zero();
    ++stops;
    calls.push_back('s');
  }
  std::vector<RobotEvent> pollEvents() override {
    std::vector<RobotEvent> out(events_.begin(), events_.end());
    events_.clear();
    return out;
  }
  Clock& clock() override { return clock_; }

  bool started = false;
  bool frames_on = true;
  long frames_until = -1;  // stop delivering frames after this many (-1: never)
  long collide_at_frame = -1;
  long fault_at_frame = -1;  // nextFrame throws RobotFault here (-1: never)
  std::size_t position = 0;
  std::size_t frames_sent = 0;
  VelocityCommand last;
  std::vector<VelocityCommand> commands;
  std::string calls;  // 'c' command, 's' stop, in order
  int stops = 0;

 private:
  RobotConfig config_;
  std::vector<Place> places_;
  ManualClock clock_;
  std::deque<RobotEvent> events_;
};

class FakeNavigatorModel : public NavigatorModel {
 public:
  explicit FakeNavigatorModel(int context_length = 3) : inner(context_length) {}

  int contextLength() const override { return inner.contextLength(); }
  std::string name() const override { return "fake-nav"; }
  std::vector<float> distances(const std::vector<cv::Mat>& context,
                               const std::vector<cv::Mat>& goals) override {
    if (throw_distances) throw std::runtime_error("fake model: distances failed");
    return inner.distances(context, goals);
  }
  std::vector<float> embedding(const std::vector<cv::Mat>& context) override {
    return inner.embedding(context);
  }
  GnmPrediction predict(const std::vector<cv::Mat>& context, const cv::Mat& goal) override {
    ++predictions;
    if (throw_predict) throw std::runtime_error("fake model: inference failed");
    GnmPrediction p;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const bool broken_now = nan_after >= 0 && predictions > nan_after;
    p.distance = nan_predict ? nan : inner.distances(context, {goal})[0];
    for (int k = 0; k < 5; ++k)
      p.waypoints.push_back({broken_now ? nan : forward * (k + 1), 0.0f, 1.0f, 0.0f});
    return p;
  }

  FakeDistanceModel inner;
  bool throw_predict = false, throw_distances = false, nan_predict = false;
  int nan_after = -1;  // >= 0: the waypoints turn NaN after this many predictions (mid-run)
  float forward = 1.0f;  // normalised units per step
  int predictions = 0;
};

inline RobotConfig testRobot(DriveType drive = DriveType::kDifferential) {
  RobotConfig r;
  r.name = "fake";
  r.drive = drive;
  r.max_v = 0.2;
  r.max_w = 0.4;
  r.frame_rate = 4;
  r.geometry.wheelbase = 0.3;
  r.geometry.max_steer_deg = 25;
  return r;
}

}  // namespace gnm::test
