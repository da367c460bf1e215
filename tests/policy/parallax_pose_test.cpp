// ParallaxPose on simulator renderings: two map views 0.8 m apart along a free line, and current
// views displaced from the first by known offsets and turns (with the camera as mapped, and
// moved on its mount as the degradation suite moves it).
#include "policy/parallax_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>

#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/world_generator.h"
#include "tests/support/moved_camera.h"

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Case {
  std::string style;
  CameraModel model;
  double fov_deg;
};

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.style + "_" +
         (info.param.model == CameraModel::kPinhole ? "pinhole" : "fisheye");
}

// A generated world of the case's style, rendered by the camera as mapped and as moved on its
// mount, a pose for map image A with 1.5 m free ahead (none where the world has none), and the
// ParallaxPose under test.
struct Scene {
  static sim::World generated(const Case& c, std::uint64_t seed) {
    sim::GeneratorOptions g;
    g.style = c.style;
    g.seed = seed;
    return sim::generateWorld(g);
  }
  static CameraConfig camera(const Case& c) {
    CameraConfig cam;
    cam.model = c.model;
    cam.fov_deg = c.fov_deg;
    cam.mount_height = 0.45;
    return cam;
  }
  static std::optional<Pose2> freeAhead(const sim::World& world) {
    const sim::OccupancyMap occupancy(world, sim::BodyBand{});
    for (double margin = 0.3; margin < 3; margin += 0.1) {
      const auto p = occupancy.freeStartPose(0.35, margin);
      if (p && occupancy.freeRun(p->x(), p->y(), p->yaw(), 0.3, 3.0) >= 1.5) return p;
    }
    return std::nullopt;
  }

  Scene(const Case& c, std::uint64_t seed)
      : world(generated(c, seed)),
        cam(camera(c)),
        mapped(world, cam),
        turned(world, test::movedCamera(cam)),
        a_pose(freeAhead(world)),
        matcher(cam),
        parallax(matcher) {}

  const sim::World world;
  const CameraConfig cam;
  const sim::Renderer mapped, turned;
  const std::optional<Pose2> a_pose;
  const FeatureMatcher matcher;
  const ParallaxPose parallax;  // with the mapped camera's model
};

class ParallaxPoseInWorlds : public ::testing::TestWithParam<Case> {};

TEST_P(ParallaxPoseInWorlds, SeparatesTheSidewaysOffsetFromTheTurn) {
  const Scene scene(GetParam(), 11);
  ASSERT_TRUE(scene.a_pose.has_value());
  const Pose2 b_in_a(0.5, 0.02, 2 * kDeg);
  const cv::Mat a = scene.mapped.render(*scene.a_pose),
                b = scene.mapped.render(*scene.a_pose * b_in_a);

  // Each fix must hold the truth within three of its own standard deviations (the sideways
  // offset and the turn trade off where the features are at one depth, and the fit says so).
  auto expectWithin = [](const ParallaxFix& fix, const Pose2& truth, double mount_deg) {
    EXPECT_NEAR(fix.camera.y(), truth.y(), 3 * fix.lateral_sd + 0.02) << truth.str();
    EXPECT_NEAR(fix.camera.yaw() / kDeg, truth.yaw() / kDeg + mount_deg,
                3 * fix.yaw_sd / kDeg + 0.5)
        << truth.str();
    EXPECT_NEAR(fix.camera.x(), truth.x(), 3 * fix.along_sd + 0.05) << truth.str();
    EXPECT_GE(fix.points, 12);
  };
  int fixes = 0;
  for (const Pose2& offset : {Pose2(0.3, 0.15, 4 * kDeg), Pose2(0.1, -0.2, -6 * kDeg),
                              Pose2(0.5, 0.0, 0.0), Pose2(-0.2, 0.1, -3 * kDeg)}) {
    const Pose2 now = *scene.a_pose * offset;
    const auto fix = scene.parallax.estimate(scene.mapped.render(now), a, b, b_in_a);
    if (!fix) continue;
    ++fixes;
    expectWithin(*fix, offset, 0.0);
    // Turned 5 deg on its mount (and lower, pitched down): the same place, a heading 5 deg left.
    const auto moved_fix = scene.parallax.estimate(scene.turned.render(now), a, b, b_in_a);
    ASSERT_TRUE(moved_fix.has_value()) << offset.str();
    expectWithin(*moved_fix, offset, 5.0);
  }
  EXPECT_GE(fixes, 3);
}

TEST_P(ParallaxPoseInWorlds, FixesFromTheRobotsOwnMotionWhereTheMapViewsShareNothing) {
  const Scene scene(GetParam(), 12);
  ASSERT_TRUE(scene.a_pose.has_value());
  // The second map view is blank: no corner of A triangulates with it.
  const cv::Mat blank(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
  const ParallaxLandmarks map =
      scene.parallax.landmarks(scene.mapped.render(*scene.a_pose), blank, Pose2(0.8, 0.0, 0.0));
  EXPECT_TRUE(map.corners.empty());
  ASSERT_GE(map.detected.size(), 50u);

  // Each step: the frame before, 0.2 m back along the robot's heading and a little scene.turned.
  const Pose2 moved(0.2, 0.0, 2 * kDeg);
  int fixes = 0, moved_fixes = 0;
  MotionEvidence nominal_motion, moved_motion;
  for (const Pose2& offset : {Pose2(0.3, 0.15, 4 * kDeg), Pose2(0.1, -0.2, -6 * kDeg),
                              Pose2(0.4, 0.0, 0.0), Pose2(-0.2, 0.1, -3 * kDeg)}) {
    const Pose2 now = *scene.a_pose * offset, before = now * moved.inverse();
    EXPECT_FALSE(scene.parallax.estimate(scene.mapped.render(now), map).has_value());
    const auto fix = scene.parallax.estimateFromMotion(
        scene.mapped.render(before), scene.mapped.render(now), moved, map, nominal_motion);
    if (fix) {
      ++fixes;
      EXPECT_NEAR(fix->camera.y(), offset.y(), 3 * fix->lateral_sd + 0.02) << offset.str();
      EXPECT_NEAR(fix->camera.x(), offset.x(), 3 * fix->along_sd + 0.05) << offset.str();
      EXPECT_NEAR(fix->camera.yaw() / kDeg, offset.yaw() / kDeg, 3 * fix->yaw_sd / kDeg + 0.5)
          << offset.str();
    }
    // Moved on its mount: the motion's direction is measured, so the offset holds; the heading
    // is the camera's, 5 deg left.
    const auto moved_fix = scene.parallax.estimateFromMotion(
        scene.turned.render(before), scene.turned.render(now), moved, map, moved_motion);
    if (moved_fix) {
      ++moved_fixes;
      EXPECT_NEAR(moved_fix->camera.y(), offset.y(), 3 * moved_fix->lateral_sd + 0.02)
          << offset.str();
      EXPECT_NEAR(moved_fix->camera.yaw() / kDeg, offset.yaw() / kDeg + 5.0,
                  3 * moved_fix->yaw_sd / kDeg + 1.0)
          << offset.str();
    }
  }
  EXPECT_GE(fixes, 3);
  EXPECT_GE(moved_fixes, 2);
  // Standing still there is no baseline and no fix.
  const cv::Mat here = scene.mapped.render(*scene.a_pose * Pose2(0.2, 0, 0));
  EXPECT_FALSE(
      scene.parallax.estimateFromMotion(here, here, Pose2(), map, nominal_motion).has_value());
}

INSTANTIATE_TEST_SUITE_P(Worlds, ParallaxPoseInWorlds,
                         ::testing::Values(Case{"office", CameraModel::kPinhole, 90.0},
                                           Case{"office", CameraModel::kFisheye, 120.0},
                                           Case{"warehouse", CameraModel::kFisheye, 120.0},
                                           Case{"corridors", CameraModel::kPinhole, 90.0}),
                         caseName);

TEST(ParallaxPose, UnrelatedOrBlankViewsGiveNoFix) {
  const CameraConfig cam;
  const FeatureMatcher matcher(cam);
  const ParallaxPose parallax(matcher);
  const cv::Mat flat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_FALSE(parallax.estimate(flat, flat, flat, Pose2(0.5, 0, 0)).has_value());
  cv::Mat noise(120, 160, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::Mat other(120, 160, CV_8UC3);
  cv::randu(other, 0, 255);
  EXPECT_FALSE(parallax.estimate(other, noise, noise, Pose2(0.5, 0, 0)).has_value());
}

}  // namespace
}  // namespace gnm
