#pragma once

#include <chrono>
#include <thread>

namespace gnm {

// Time as a robot sees it. Hardware drivers use the steady wall clock; the simulator supplies
// its own, so simulated runs go as fast as the machine allows.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;
  virtual void sleepUntil(double t) = 0;
};

class SteadyClock : public Clock {
 public:
  double now() const override {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
  }
  void sleepUntil(double t) override {
    const double dt = t - now();
    if (dt > 0) std::this_thread::sleep_for(std::chrono::duration<double>(dt));
  }
};

}  // namespace gnm
