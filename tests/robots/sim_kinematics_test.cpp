// Kinematics against closed forms: straight lines, constant-curvature circles (differential and
// bicycle), first-order lag (holonomic), acceleration limits, steering clipped, damage.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robots/sim/kinematics.h"
#include "tests/robots/sim_test_worlds.h"

namespace gnm::sim {
namespace {

using test::testRobot;

BaseState run(const Kinematics& k, BaseState s, const VelocityCommand& cmd, double seconds,
              double dt = 0.01) {
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < n; ++i) s = k.step(s, cmd, dt);
  return s;
}

TEST(Kinematics, StraightLine) {
  const Kinematics k(testRobot(), {});
  BaseState s;
  s.pose = Pose2(1, 2, 0.5);
  s.v = 0.3;
  s = run(k, s, {0.3, 0, 0}, 4.0);
  EXPECT_NEAR(s.pose.x(), 1 + 0.3 * 4 * std::cos(0.5), 1e-3);
  EXPECT_NEAR(s.pose.y(), 2 + 0.3 * 4 * std::sin(0.5), 1e-3);
  EXPECT_NEAR(s.pose.yaw(), 0.5, 1e-9);
}

TEST(Kinematics, DifferentialCircleOfRadiusVOverW) {
  const Kinematics k(testRobot(), {});
  BaseState s;
  s.v = 0.4;
  s.w = 0.8;  // already moving: the closed form holds from t = 0
  const double T = 3.0, R = 0.4 / 0.8;
  s = run(k, s, {0.4, 0, 0.8}, T);
  EXPECT_NEAR(s.pose.x(), R * std::sin(0.8 * T), 1e-9);
  EXPECT_NEAR(s.pose.y(), R * (1 - std::cos(0.8 * T)), 1e-9);
  EXPECT_NEAR(s.pose.yaw(), wrapAngle(0.8 * T), 1e-9);
}

TEST(Kinematics, BicycleCircleAndSteeringLimit) {
  const RobotConfig r = testRobot(DriveType::kAckermann);  // wheelbase 0.5, max steer 30 deg
  const Kinematics k(r, {});
  // Within the steering limit: the circle of radius v / w.
  BaseState s;
  const double w = 0.5, T = 2.0;
  s.v = 0.5;
  s.w = w;
  s.steer = std::atan(0.5 * w / 0.5);
  s = run(k, s, {0.5, 0, w}, T);
  EXPECT_NEAR(s.steer, std::atan(0.5 * w / 0.5), 1e-12);
  EXPECT_NEAR(s.pose.x(), (0.5 / w) * std::sin(w * T), 1e-6);
  EXPECT_NEAR(s.pose.y(), (0.5 / w) * (1 - std::cos(w * T)), 1e-6);
  // Asking for more: the tightest circle the steering allows, radius L / tan(max_steer).
  const double R = 0.5 / std::tan(30 * std::numbers::pi / 180), wmax = 0.5 / R;
  BaseState t;
  t.v = 0.5;
  t.w = wmax;
  t.steer = 30 * std::numbers::pi / 180;
  t = run(k, t, {0.5, 0, 1.0}, T);  // asks for radius 0.5 m
  EXPECT_NEAR(t.steer, 30 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(t.pose.x(), R * std::sin(wmax * T), 1e-6);
  EXPECT_NEAR(t.pose.y(), R * (1 - std::cos(wmax * T)), 1e-6);
  // It cannot turn in place.
  BaseState u;
  u = run(k, u, {0, 0, 1.0}, 1.0);
  EXPECT_NEAR(u.pose.yaw(), 0.0, 1e-12);
  EXPECT_NEAR(u.pose.x(), 0.0, 1e-12);
}

TEST(Kinematics, HolonomicFirstOrderLag) {
  RobotConfig r = testRobot(DriveType::kHolonomic);
  r.velocity_lag = 0.3;
  const Kinematics k(r, {});
  BaseState s;
  const double T = 0.9, vc = 0.4, tau = 0.3;
  s = run(k, s, {vc, 0, 0}, T);
  EXPECT_NEAR(s.v, vc * (1 - std::exp(-T / tau)), 1e-9);
  EXPECT_NEAR(s.pose.x(), vc * (T - tau * (1 - std::exp(-T / tau))), 1e-4);
  // Sideways too: vy follows with the same lag, and the pose moves left.
  BaseState l;
  l = run(k, l, {0, vc, 0}, T);
  EXPECT_NEAR(l.vy, vc * (1 - std::exp(-T / tau)), 1e-9);
  EXPECT_NEAR(l.pose.y(), vc * (T - tau * (1 - std::exp(-T / tau))), 1e-4);
  EXPECT_NEAR(l.pose.x(), 0.0, 1e-12);
}

TEST(Kinematics, AccelerationLimitFromRest) {
  RobotConfig r = testRobot();
  r.max_acc = 0.2;
  r.max_alpha = 0.5;
  const Kinematics k(r, {});
  BaseState s = run(k, BaseState{}, {0.5, 0, 0}, 1.0);
  EXPECT_NEAR(s.v, 0.2, 1e-9);
  EXPECT_NEAR(s.pose.x(), 0.5 * 0.2 * 1.0 * 1.0, 1e-9) << "x = a t^2 / 2";
  BaseState w = run(k, BaseState{}, {0, 0, 1.0}, 1.0);
  EXPECT_NEAR(w.w, 0.5, 1e-9);
  EXPECT_NEAR(w.pose.yaw(), 0.25, 1e-9);
}

TEST(Kinematics, CommandsAreClippedAndSteeringScaled) {
  const RobotConfig r = testRobot();  // max_v 0.5, max_w 1.0
  Degradations d;
  d.steer_scale = 0.25;
  const Kinematics k(r, d);
  const VelocityCommand c = k.clip({2.0, 3.0, -5.0});
  EXPECT_DOUBLE_EQ(c.v, 0.5);
  EXPECT_DOUBLE_EQ(c.vy, 0.0) << "a differential base has no sideways speed";
  EXPECT_DOUBLE_EQ(c.w, -0.25);
  EXPECT_DOUBLE_EQ(Kinematics(r, {}).clip({-2.0, 0, 0}).v, -0.5);
}

TEST(Kinematics, CurvatureBiasCurvesAStraightCommand) {
  Degradations d;
  d.curvature_bias = 0.5;  // 1/m: commanded straight, it drives a circle of radius 2 m
  const Kinematics k(testRobot(), d);
  BaseState s;
  s.v = 0.4;
  s = run(k, s, {0.4, 0, 0}, 2.0);
  const double w = 0.5 * 0.4, R = 2.0;
  EXPECT_NEAR(s.pose.yaw(), w * 2.0, 1e-9);
  EXPECT_NEAR(s.pose.x(), R * std::sin(w * 2.0), 1e-9);
  EXPECT_NEAR(s.pose.y(), R * (1 - std::cos(w * 2.0)), 1e-9);
}

}  // namespace
}  // namespace gnm::sim
