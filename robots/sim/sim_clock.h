#pragma once

#include <functional>

#include "core/clock.h"

namespace gnm::sim {

// Simulated time. now() is the simulator's time; sleepUntil(t) runs the simulation to t (the
// held command applies meanwhile), paced to the wall clock when the run is real time.
class SimClock : public Clock {
 public:
  explicit SimClock(std::function<void(double)> advance_to) : advance_to_(std::move(advance_to)) {}
  double now() const override { return now_; }
  void sleepUntil(double t) override {
    if (t > now_) advance_to_(t);
  }
  void set(double t) { now_ = t; }

 private:
  std::function<void(double)> advance_to_;
  double now_ = 0.0;
};

}  // namespace gnm::sim
