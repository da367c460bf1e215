// One behavioural suite every registered waypoint controller passes, on every kind of base it
// accepts (OMPL-style: a new controller is in the suite by registering). Controller-specific
// closed forms stay in controller_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"
#include "robots/controllers/command_limits.h"
#include "robots/controllers/make_controller.h"

namespace gnm {
namespace {

RobotConfig base(DriveType drive) {
  RobotConfig r;
  r.name = toString(drive);
  r.drive = drive;
  r.max_v = 0.5;
  r.max_w = 1.0;
  r.frame_rate = 4;
  if (drive == DriveType::kAckermann) {
    r.geometry.wheelbase = 0.33;
    r.geometry.max_steer_deg = 25;
  }
  return r;
}

// Five cumulative waypoints whose third (the default tracked one) is at (x, y).
std::vector<NormalisedWaypoint> toward(double x, double y) {
  std::vector<NormalisedWaypoint> w;
  for (int k = 0; k < 5; ++k) {
    const double f = (k + 1) / 3.0;
    w.push_back({x * f, y * f, 1, 0});
  }
  return w;
}

struct Case {
  std::string controller;
  DriveType drive;
};

std::vector<Case> everyControllerOnEveryBaseItAccepts() {
  std::vector<Case> cases;
  for (const std::string& name : controllerRegistry().names())
    for (DriveType drive :
         {DriveType::kDifferential, DriveType::kAckermann, DriveType::kHolonomic}) {
      RobotConfig r = base(drive);
      r.controller.type = name;
      try {
        makeWaypointController(r);
        cases.push_back({name, drive});
      } catch (const InputError&) {  // this base cannot use it (a holonomic tracker on wheels)
      }
    }
  return cases;
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.controller; }

class EveryController : public ::testing::TestWithParam<Case> {
 protected:
  RobotConfig robot() const {
    RobotConfig r = base(GetParam().drive);
    r.controller.type = GetParam().controller;
    return r;
  }
};

TEST_P(EveryController, NeverCommandsOutsideTheRobotsLimits) {
  const RobotConfig r = robot();
  const auto controller = makeWaypointController(r);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-50, 50);
  for (int i = 0; i < 500; ++i) {
    auto w = toward(u(rng), u(rng));
    w[2].cos_yaw = std::cos(u(rng));
    w[2].sin_yaw = std::sin(u(rng));
    const VelocityCommand c = controller->compute(w, r);
    EXPECT_TRUE(withinLimits(c, r)) << c.v << " " << c.vy << " " << c.w;
    EXPECT_TRUE(std::isfinite(c.v) && std::isfinite(c.vy) && std::isfinite(c.w));
  }
}

TEST_P(EveryController, GoesTowardTheWaypoint) {
  const RobotConfig r = robot();
  const auto controller = makeWaypointController(r);
  const VelocityCommand ahead = controller->compute(toward(2, 0), r);
  EXPECT_GT(ahead.v, 0.0);
  EXPECT_NEAR(ahead.w, 0.0, 1e-9);
  EXPECT_NEAR(ahead.vy, 0.0, 1e-9);
  // Left is +y: the base turns left or, holonomic, moves left.
  const VelocityCommand left = controller->compute(toward(1, 1), r);
  EXPECT_GT(left.w + left.vy, 0.0);
  const VelocityCommand right = controller->compute(toward(1, -1), r);
  EXPECT_LT(right.w + right.vy, 0.0);
}

TEST_P(EveryController, RefusesWaypointsItCannotTrack) {
  const RobotConfig r = robot();
  const auto controller = makeWaypointController(r);
  EXPECT_THROW(controller->compute({}, r), std::invalid_argument);
  EXPECT_THROW(controller->compute(std::vector<NormalisedWaypoint>(2), r), std::invalid_argument);
  EXPECT_EQ(controller->name(), GetParam().controller);
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryController,
                         ::testing::ValuesIn(everyControllerOnEveryBaseItAccepts()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.controller + "_" + toString(info.param.drive);
                         });

TEST(EveryController, CoversEachControllerOnTheBasesThatTakeIt) {
  // authors and pure_pursuit on all three bases, holonomic on holonomic ones only.
  EXPECT_EQ(everyControllerOnEveryBaseItAccepts().size(), 7u);
}

}  // namespace
}  // namespace gnm
