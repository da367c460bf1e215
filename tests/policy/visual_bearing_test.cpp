// VisualBearing against known rotations: frames rendered by the simulator from one place with
// the heading turned by a known angle, for a pinhole and a fisheye camera.
#include "policy/visual_bearing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/world_generator.h"

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

CameraConfig camera(CameraModel model, double fov_deg) {
  CameraConfig c;
  c.model = model;
  c.fov_deg = fov_deg;
  c.mount_height = 0.45;
  return c;
}

class BearingFromRotation : public ::testing::TestWithParam<CameraConfig> {};

TEST_P(BearingFromRotation, RecoversTheTurnWithItsSign) {
  sim::GeneratorOptions g;
  g.style = "office";
  g.seed = 5;
  const sim::World world = sim::generateWorld(g);
  const CameraConfig cam = GetParam();
  const sim::Renderer renderer(world, cam);
  VisualBearing bearing(cam);
  const Pose2 place = *sim::OccupancyMap(world, sim::BodyBand{}).freeStartPose(0.3);
  const cv::Mat target = renderer.render(place);
  for (double turn_deg : {-15.0, -5.0, 5.0, 15.0}) {
    // The robot faces turn_deg left of the target's heading: it must turn right by as much.
    const cv::Mat now = renderer.render(Pose2(place.x(), place.y(), place.yaw() + turn_deg * kDeg));
    const auto b = bearing.estimate(now, target);
    ASSERT_TRUE(b.has_value()) << "turn " << turn_deg;
    EXPECT_NEAR(b->bearing / kDeg, -turn_deg, 3.0) << "turn " << turn_deg;
  }
  const auto same = bearing.estimate(target, target);
  ASSERT_TRUE(same.has_value());
  EXPECT_NEAR(same->bearing, 0.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Cameras, BearingFromRotation,
                         ::testing::Values(camera(CameraModel::kPinhole, 90.0),
                                           camera(CameraModel::kFisheye, 120.0)));

TEST(VisualBearing, NoTextureNoEstimate) {
  VisualBearing bearing(CameraConfig{});
  const cv::Mat flat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_FALSE(bearing.estimate(flat, flat).has_value());
}

}  // namespace
}  // namespace gnm
