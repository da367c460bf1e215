#include "core/pose.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace gnm {
namespace {

constexpr double kPi = std::numbers::pi;

class RandomPoses : public ::testing::Test {
 protected:
  Pose2 next() {
    std::uniform_real_distribution<double> xy(-50, 50), yaw(-10, 10);
    return Pose2(xy(rng_), xy(rng_), yaw(rng_));
  }
  std::mt19937 rng_{12345};
};

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrapAngle(0.0), 0.0, 1e-12);
  EXPECT_NEAR(wrapAngle(3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(2 * kPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(wrapAngle(-2 * kPi - 0.25), -0.25, 1e-12);
  for (double a = -40; a < 40; a += 0.37) {
    const double w = wrapAngle(a);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-9);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-9);
  }
}

TEST(Pose2, ComposeKnownValues) {
  const Pose2 a(1, 2, kPi / 2);
  const Pose2 b(3, 0, 0);
  const Pose2 c = a * b;  // 3 m forward of a, which faces +y
  EXPECT_TRUE(c.isApprox(Pose2(1, 5, kPi / 2), 1e-12)) << c.str();
  EXPECT_TRUE(a.transformPoint({1, 0}).isApprox(Eigen::Vector2d(1, 3)));
}

TEST_F(RandomPoses, InverseIsTwoSided) {
  for (int i = 0; i < 500; ++i) {
    const Pose2 p = next();
    EXPECT_TRUE((p * p.inverse()).isApprox(Pose2(), 1e-9));
    EXPECT_TRUE((p.inverse() * p).isApprox(Pose2(), 1e-9));
    EXPECT_TRUE(p.inverse().inverse().isApprox(p, 1e-9));
  }
}

TEST_F(RandomPoses, ComposeIsAssociative) {
  for (int i = 0; i < 500; ++i) {
    const Pose2 a = next(), b = next(), c = next();
    EXPECT_TRUE(((a * b) * c).isApprox(a * (b * c), 1e-8));
  }
}

TEST_F(RandomPoses, RelativeRoundTrips) {
  for (int i = 0; i < 500; ++i) {
    const Pose2 a = next(), b = next();
    const Pose2 rel = a.relative(b);
    EXPECT_TRUE((a * rel).isApprox(b, 1e-8));
    EXPECT_TRUE(((a * b).inverse()).isApprox(b.inverse() * a.inverse(), 1e-8));
  }
}

TEST_F(RandomPoses, MatrixRoundTripsAndMatchesCompose) {
  for (int i = 0; i < 500; ++i) {
    const Pose2 a = next(), b = next();
    EXPECT_TRUE(Pose2::fromMatrix(a.matrix()).isApprox(a, 1e-9));
    EXPECT_TRUE(Pose2::fromMatrix(a.matrix() * b.matrix()).isApprox(a * b, 1e-8));
    EXPECT_GE(a.yaw(), -kPi);
    EXPECT_LT(a.yaw(), kPi);
  }
}

}  // namespace
}  // namespace gnm
