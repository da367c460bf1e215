// PlaceVerifier on simulator renderings: views along a line through a generated world are the
// map; the current frame, taken at one of them with the camera moved (lower, pitched down,
// turned), must be recognised as that place.
#include "policy/place_verifier.h"

#include <gtest/gtest.h>

#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/world_generator.h"
#include "tests/support/moved_camera.h"

namespace gnm {
namespace {

TEST(PlaceVerifier, RecognisesAPlaceSeenWithAMovedCamera) {
  sim::GeneratorOptions g;
  g.style = "warehouse";
  g.seed = 7;
  const sim::World world = sim::generateWorld(g);
  const sim::OccupancyMap occupancy(world, sim::BodyBand{});
  CameraConfig healthy;
  healthy.model = CameraModel::kFisheye;
  healthy.fov_deg = 120;
  healthy.mount_height = 0.45;
  const sim::Renderer map_camera(world, healthy), robot_camera(world, test::movedCamera(healthy));

  // Eight places 0.6 m apart along the start pose's heading, as free as the world allows.
  const Pose2 start = *occupancy.freeStartPose(0.3);
  std::vector<std::pair<NodeId, cv::Mat>> map;
  std::vector<Pose2> poses;
  for (int k = 0; k < 8; ++k) {
    const Pose2 p = start * Pose2(0.6 * k, 0, 0);
    if (!occupancy.discFree(p.x(), p.y(), 0.1)) break;
    poses.push_back(p);
    map.emplace_back(k, map_camera.render(p));
  }
  ASSERT_GE(map.size(), 5u) << "the generated world has no free line here";

  VisualBearing bearing(healthy);
  const PlaceVerifier verifier(bearing, 30);
  int recognised = 0;
  for (std::size_t k = 0; k < map.size(); ++k) {
    const auto place = verifier.verify(robot_camera.render(poses[k]), map);
    if (place) {
      EXPECT_LE(std::abs(*place - static_cast<NodeId>(k)), 1) << "at place " << k;
      ++recognised;
    }
  }
  EXPECT_GE(recognised, static_cast<int>(map.size()) * 3 / 4);  // 8 of 8 when written

  // A view of nowhere in the map (a blank wall of one colour) is nobody's place.
  const cv::Mat blank(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_FALSE(verifier.verify(blank, map).has_value());
  // Too few candidates to tell one apart: no opinion.
  EXPECT_FALSE(verifier.verify(map[0].second, {map[0], map[1]}).has_value());
}

}  // namespace
}  // namespace gnm
