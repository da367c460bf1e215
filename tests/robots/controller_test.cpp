// Waypoint controllers against closed forms, and their limits: whatever the waypoints, the
// command stays within the robot's max_v, max_w (and the ackermann steering limit).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/errors.h"
#include "robots/controllers/authors_controller.h"
#include "robots/controllers/command_limits.h"
#include "robots/controllers/holonomic_controller.h"
#include "robots/controllers/make_controller.h"
#include "robots/controllers/pure_pursuit_controller.h"
#include "robots/controllers/turn_in_place.h"

namespace gnm {
namespace {

RobotConfig locobot() {
  RobotConfig r;
  r.name = "locobot";
  r.drive = DriveType::kDifferential;
  r.max_v = 0.2;
  r.max_w = 0.4;
  r.frame_rate = 4;
  return r;
}

RobotConfig car() {
  RobotConfig r;
  r.name = "car";
  r.drive = DriveType::kAckermann;
  r.max_v = 1.2;
  r.max_w = 2.0;
  r.frame_rate = 4;
  r.geometry.wheelbase = 0.33;
  r.geometry.max_steer_deg = 25;
  return r;
}

RobotConfig drone() {
  RobotConfig r;
  r.name = "drone";
  r.drive = DriveType::kHolonomic;
  r.max_v = 0.5;
  r.max_w = 1.0;
  r.frame_rate = 4;
  return r;
}

// Five cumulative waypoints with waypoint `index` at (x, y) and the others on the way there.
std::vector<NormalisedWaypoint> toward(double x, double y, int index = 2, double yaw = 0) {
  std::vector<NormalisedWaypoint> w;
  for (int k = 0; k < 5; ++k) {
    const double f = static_cast<double>(k + 1) / (index + 1);
    w.push_back({x * f, y * f, std::cos(yaw), std::sin(yaw)});
  }
  return w;
}

TEST(AuthorsController, ClosedForm) {
  const RobotConfig r = locobot();  // 0.05 m per unit, DT 0.25 s
  const AuthorsController c(2);
  // dx = 0.02 m, dy = 0.01 m: v = 0.08 m/s, w = atan(0.5) / 0.25 (clipped to 0.4).
  VelocityCommand cmd = c.compute(toward(0.4, 0.2), r);
  EXPECT_NEAR(cmd.v, 0.02 / 0.25, 1e-12);
  EXPECT_NEAR(cmd.w, 0.4, 1e-12);
  EXPECT_EQ(cmd.vy, 0.0);
  // a gentle one that is not clipped: dy / dx = 0.05, w = atan(0.05) * 4 = 0.1998
  cmd = c.compute(toward(0.4, 0.02), r);
  EXPECT_NEAR(cmd.w, std::atan(0.05) * 4, 1e-12);
  // far ahead: v clipped to max_v
  cmd = c.compute(toward(10, 0), r);
  EXPECT_DOUBLE_EQ(cmd.v, 0.2);
  EXPECT_DOUBLE_EQ(cmd.w, 0.0);
}

TEST(AuthorsController, DxZeroTurnsAndNeverReverses) {
  const RobotConfig r = locobot();
  const AuthorsController c(2);
  VelocityCommand cmd = c.compute(toward(0, 1), r);  // sign(dy) * pi / (2 DT), clipped
  EXPECT_DOUBLE_EQ(cmd.v, 0.0);
  EXPECT_DOUBLE_EQ(cmd.w, 0.4);
  cmd = c.compute(toward(0, -1), r);
  EXPECT_DOUBLE_EQ(cmd.w, -0.4);
  RobotConfig fast = r;
  fast.max_w = 100;
  cmd = c.compute(toward(0, 1), fast);
  EXPECT_NEAR(cmd.w, std::numbers::pi / (2 * 0.25), 1e-12);
  // both ~0: turn to the predicted heading, yaw / DT
  cmd = c.compute(toward(0, 0, 2, 0.05), fast);
  EXPECT_NEAR(cmd.w, 0.05 / 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(cmd.v, 0.0);
  // behind: v clipped to 0 (never reverse)
  cmd = c.compute(toward(-2, 0.1), r);
  EXPECT_DOUBLE_EQ(cmd.v, 0.0);
}

TEST(TurnInPlace, ATargetBehindTheAuthorsControllerTurnsTheRobotTowardIt) {
  const RobotConfig r = locobot();
  const AuthorsController c(2);
  // Behind and a little to the right: the authors' conversion gives no speed and a small turn
  // the wrong way (atan(dy / dx) with dx < 0); the robot turns right, at most max_w.
  const auto behind = toward(-2, -0.1);
  const VelocityCommand raw = c.compute(behind, r);
  ASSERT_DOUBLE_EQ(raw.v, 0.0);
  EXPECT_GT(raw.w, 0.0);
  const VelocityCommand cmd = turnInPlaceIfStalled(raw, behind, r);
  EXPECT_DOUBLE_EQ(cmd.v, 0.0);
  EXPECT_DOUBLE_EQ(cmd.w, -r.max_w);
  // A small turn toward a target behind on the left becomes a turn left.
  EXPECT_GT(turnInPlaceIfStalled(c.compute(toward(-2, 0.1), r), toward(-2, 0.1), r).w, 0.0);
}

TEST(TurnInPlace, LeavesMovingTurningAndAckermannCommandsAlone) {
  const RobotConfig r = locobot();
  const AuthorsController c(2);
  const auto ahead = toward(0.4, 0.2);
  const VelocityCommand driving = c.compute(ahead, r);
  EXPECT_DOUBLE_EQ(turnInPlaceIfStalled(driving, ahead, r).v, driving.v);
  // The controller's own turn in place toward a target abeam stays as it is.
  const auto abeam = toward(1e-9, 1);
  const VelocityCommand turning = c.compute(abeam, r);
  EXPECT_DOUBLE_EQ(turnInPlaceIfStalled(turning, abeam, r).w, turning.w);
  // A turn in place toward a target behind (pure pursuit's) stays as it is too.
  const VelocityCommand toward_behind{0.0, 0.0, -0.3};
  EXPECT_DOUBLE_EQ(turnInPlaceIfStalled(toward_behind, toward(-2, -0.1), r).w, -0.3);
  // A target where the robot already is: nothing to do.
  EXPECT_DOUBLE_EQ(turnInPlaceIfStalled(VelocityCommand{}, toward(0, 0), r).w, 0.0);
  // A car cannot turn in place: its command is its controller's.
  const RobotConfig ackermann = car();
  EXPECT_DOUBLE_EQ(turnInPlaceIfStalled(VelocityCommand{}, toward(-2, 0.5), ackermann).w, 0.0);
}

TEST(AuthorsController, TracksTheConfiguredWaypoint) {
  const RobotConfig r = locobot();
  auto w = toward(0.4, 0.0);
  w[0] = {0.1, 0.0, 1, 0};
  EXPECT_NEAR(AuthorsController(0).compute(w, r).v, 0.1 * 0.05 * 4, 1e-12);
  EXPECT_THROW(AuthorsController(7).compute(w, r), std::invalid_argument);
  EXPECT_THROW(AuthorsController(0).compute({}, r), std::invalid_argument);
}

TEST(PurePursuitController, StraightAndArcClosedForm) {
  const RobotConfig r = locobot();
  const PurePursuitController c(2, 0.0);
  // straight ahead 0.06 m in 3 periods (0.75 s): v = 0.08, w = 0
  VelocityCommand cmd = c.compute(toward(1.2, 0), r);
  EXPECT_NEAR(cmd.v, 0.06 / 0.75, 1e-12);
  EXPECT_NEAR(cmd.w, 0.0, 1e-12);
  // an arc: target (0.06, 0.02) m; k = 2y / L^2; arc = phi L / sin(phi)
  cmd = c.compute(toward(1.2, 0.1), r);
  const double x = 0.06, y = 0.005, l2 = x * x + y * y, phi = std::atan2(y, x);
  const double k = 2 * y / l2, arc = phi * std::sqrt(l2) / std::sin(phi);
  const double v = arc / 0.75;
  ASSERT_LT(v * k, r.max_w);
  EXPECT_NEAR(cmd.v, v, 1e-12);
  EXPECT_NEAR(cmd.w, v * k, 1e-12);
}

TEST(PurePursuitController, SlowsDownOnTightArcsToKeepMaxW) {
  const RobotConfig r = locobot();
  const PurePursuitController c(2, 0.0);
  const VelocityCommand cmd = c.compute(toward(0.5, 0.5), r);  // 45 degrees, short
  EXPECT_NEAR(std::abs(cmd.w), r.max_w, 1e-12);
  const double x = 0.025, y = 0.025;
  EXPECT_NEAR(cmd.w / cmd.v, 2 * y / (x * x + y * y), 1e-9);  // still on the arc
}

TEST(PurePursuitController, AckermannRespectsTheSteeringLimit) {
  const RobotConfig r = car();
  const double k_max = std::tan(25 * std::numbers::pi / 180) / 0.33;
  EXPECT_NEAR(PurePursuitController::maxCurvature(r), k_max, 1e-12);
  const PurePursuitController c(2, 0.0);
  // 0.3 m per unit: target (0.3, 0.3) m needs k = 3.33 > k_max = 1.41
  VelocityCommand cmd = c.compute(toward(1, 1), r);
  EXPECT_GT(cmd.v, 0);
  EXPECT_NEAR(cmd.w / cmd.v, k_max, 1e-9);
  // behind: forward on the tightest arc, never reversing, never turning in place
  cmd = c.compute(toward(-1, -0.2), r);
  EXPECT_GT(cmd.v, 0);
  EXPECT_NEAR(cmd.w / cmd.v, -k_max, 1e-9);
}

TEST(PurePursuitController, DifferentialTurnsInPlaceTowardTargetsBehind) {
  const RobotConfig r = locobot();
  const VelocityCommand cmd = PurePursuitController(2, 0).compute(toward(-1, 0.3), r);
  EXPECT_DOUBLE_EQ(cmd.v, 0.0);
  EXPECT_DOUBLE_EQ(cmd.w, r.max_w);
}

TEST(PurePursuitController, LookaheadPicksAFartherWaypoint) {
  const RobotConfig r = locobot();
  const auto w = toward(1.2, 0);  // waypoint k at 0.02 (k + 1) m
  const VelocityCommand near = PurePursuitController(0, 0).compute(w, r);
  const VelocityCommand far = PurePursuitController(0, 0.09).compute(w, r);  // picks k = 4
  EXPECT_NEAR(near.v, 0.02 / 0.25, 1e-12);
  EXPECT_NEAR(far.v, 0.1 / 1.25, 1e-12);
}

TEST(HolonomicController, ClosedForm) {
  const RobotConfig r = drone();  // 0.125 m per unit, horizon 0.75 s
  const HolonomicController c(2, 1.0);
  const VelocityCommand cmd = c.compute(toward(1, 0.5, 2, 0.3), r);
  EXPECT_NEAR(cmd.v, 0.125 / 0.75, 1e-12);
  EXPECT_NEAR(cmd.vy, 0.0625 / 0.75, 1e-12);
  EXPECT_NEAR(cmd.w, 0.3 / 0.75, 1e-12);
  // too fast: scaled onto max_v, direction kept
  const VelocityCommand fast = c.compute(toward(10, 10), r);
  EXPECT_NEAR(std::hypot(fast.v, fast.vy), r.max_v, 1e-12);
  EXPECT_NEAR(fast.v, fast.vy, 1e-12);
}

TEST(Controllers, ClampingAlwaysHolds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-50, 50);
  for (const RobotConfig& r : {locobot(), car(), drone()}) {
    std::vector<std::unique_ptr<WaypointController>> cs;
    cs.push_back(std::make_unique<AuthorsController>(2));
    cs.push_back(std::make_unique<PurePursuitController>(2, 0.0));
    cs.push_back(std::make_unique<PurePursuitController>(1, 0.5));
    if (r.drive == DriveType::kHolonomic) cs.push_back(std::make_unique<HolonomicController>(2, 2));
    const double k_max = PurePursuitController::maxCurvature(r);
    for (int i = 0; i < 2000; ++i) {
      const double yaw = u(rng);
      auto w = toward(u(rng), u(rng), 2, yaw);
      if (i % 10 == 0) w[2].x = 0;
      if (i % 20 == 0) w[2].y = 0;
      for (const auto& c : cs) {
        const VelocityCommand cmd = c->compute(w, r);
        EXPECT_TRUE(withinLimits(cmd, r)) << c->name() << " " << cmd.v << " " << cmd.w;
        if (c->name() != "holonomic") {
          EXPECT_GE(cmd.v, 0.0) << c->name();
        }
        if (c->name() == "pure_pursuit" && cmd.v > 1e-9) {
          EXPECT_LE(std::abs(cmd.w / cmd.v), k_max + 1e-9);
        }
      }
    }
  }
}

TEST(CommandLimits, ClampsNonFiniteAndOutOfRange) {
  const RobotConfig r = locobot();
  VelocityCommand c = clampCommand({NAN, 5, -9}, r);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.vy, 0.0);  // differential: no sideways
  EXPECT_DOUBLE_EQ(c.w, -0.4);
  c = clampCommand({-1, 0, INFINITY}, r);
  EXPECT_DOUBLE_EQ(c.v, -0.2);
  EXPECT_EQ(c.w, 0.0);
  EXPECT_DOUBLE_EQ(clampCommand({-1, 0, 0}, r, false).v, 0.0);
}

TEST(MakeController, FromConfig) {
  RobotConfig r = locobot();
  EXPECT_EQ(makeWaypointController(r)->name(), "authors");
  r.controller.type = "pure_pursuit";
  EXPECT_EQ(makeWaypointController(r)->name(), "pure_pursuit");
  r.controller.type = "holonomic";
  EXPECT_THROW(makeWaypointController(r), InputError);
  EXPECT_EQ(makeWaypointController(drone() /* authors */)->name(), "authors");
  RobotConfig d = drone();
  d.controller.type = "holonomic";
  EXPECT_EQ(makeWaypointController(d)->name(), "holonomic");
  d.controller.type = "nav2";
  EXPECT_THROW(makeWaypointController(d), InputError);
}

}  // namespace
}  // namespace gnm
