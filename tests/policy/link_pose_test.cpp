// The relative pose of a link between two traversals, from their images (ParallaxLinkPose), and
// poseLinks() giving both directions of each link one pose: simulator renderings of one place
// taught twice, the second time from a known offset and in another odometry frame.
#include "policy/link_pose.h"

#include <gtest/gtest.h>

#include <numbers>

#include "policy/view_place_check.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/world_generator.h"

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Taught {
  Taught() : world(generated()), mapped(world, camera()) {
    const sim::OccupancyMap occupancy(world, sim::BodyBand{});
    for (double margin = 0.3; margin < 3 && !a_pose; margin += 0.1) {
      const auto p = occupancy.freeStartPose(0.35, margin);
      if (p && occupancy.freeRun(p->x(), p->y(), p->yaw(), 0.3, 3.0) >= 1.5) a_pose = p;
    }
  }
  static sim::World generated() {
    sim::GeneratorOptions g;
    g.style = "office";
    g.seed = 11;
    return sim::generateWorld(g);
  }
  static CameraConfig camera() {
    CameraConfig cam;
    cam.model = CameraModel::kFisheye;
    cam.fov_deg = 150;
    cam.mount_height = 0.45;
    return cam;
  }
  // Traversal 0: nodes 0 and 1, 0.5 m apart, at their world poses (odometry = world). Traversal
  // 1: node 2 at `offset` from node 0, its odometry in a frame of its own.
  void build(const Pose2& offset) {
    const Pose2 poses[] = {*a_pose, *a_pose * Pose2(0.5, 0.0, 0.0), *a_pose * offset};
    const Pose2 odometry[] = {poses[0], poses[1], Pose2(7.0, -3.0, 1.0)};
    for (int i = 0; i < 3; ++i) {
      MapNode n;
      n.id = i;
      n.image = "images/" + std::to_string(i) + ".png";
      n.odometry = odometry[i];
      n.time = i;
      n.traversal = i < 2 ? 0 : 1;
      map.addNode(n);
      images.put(map.node(i), mapped.render(poses[i]));
    }
  }

  const sim::World world;
  const sim::Renderer mapped;
  std::optional<Pose2> a_pose;
  TopoMap map;
  NodeImages images;
};

TEST(LinkPose, PlacesTheOtherTraversalsNodeFromTheImages) {
  Taught t;
  ASSERT_TRUE(t.a_pose);
  const Pose2 offset(0.2, 0.25, 6 * kDeg);
  t.build(offset);
  ParallaxLinkPose poser(t.images, {{0, Taught::camera()}, {1, Taught::camera()}});
  const auto pose = poser.estimate(t.map, 0, 2);
  ASSERT_TRUE(pose.has_value());
  EXPECT_NEAR(pose->to_in_from.x(), offset.x(), 3 * pose->sd_xy + 0.05);
  EXPECT_NEAR(pose->to_in_from.y(), offset.y(), 3 * pose->sd_xy + 0.03);
  EXPECT_NEAR(pose->to_in_from.yaw() / kDeg, offset.yaw() / kDeg, 3 * pose->sd_yaw / kDeg + 1.0);
  // From the other side (its traversal has one node, so no structure of its own): the inverse.
  const auto back = poser.estimate(t.map, 2, 0);
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE((back->to_in_from * pose->to_in_from).isApprox(Pose2(), 1e-9));
}

TEST(LinkPose, EveryLinkBetweenTraversalsGetsOnePoseBothWays) {
  Taught t;
  ASSERT_TRUE(t.a_pose);
  t.build(Pose2(0.1, -0.2, -4 * kDeg));
  t.map.addEdge({0, 1, 1.0, EdgeKind::kTemporal, ""});
  t.map.addEdge({0, 2, 1.0, EdgeKind::kLinked, "m"});
  t.map.addEdge({2, 0, 1.2, EdgeKind::kLinked, "m"});
  ParallaxLinkPose poser(t.images, {{0, Taught::camera()}, {1, Taught::camera()}});
  const LinkPoseReport r = poseLinks(t.map, poser);
  EXPECT_EQ(r.asked, 1u);
  EXPECT_EQ(r.posed, 1u);
  const MapEdge& there = t.map.edge(0, 2);
  const MapEdge& back = t.map.edge(2, 0);
  ASSERT_TRUE(there.pose && back.pose);
  EXPECT_TRUE((there.pose->to_in_from * back.pose->to_in_from).isApprox(Pose2(), 1e-9));
  EXPECT_FALSE(t.map.edge(0, 1).pose) << "within a traversal the odometry says it";
  EXPECT_EQ(poseLinks(t.map, poser).asked, 0u) << "a posed link is not asked again";

  // A traversal whose camera is not known gets nothing.
  t.map.setEdge({0, 2, 1.0, EdgeKind::kLinked, "m"});
  ParallaxLinkPose blind(t.images, {{0, Taught::camera()}});
  const LinkPoseReport none = poseLinks(t.map, blind);
  EXPECT_EQ(none.unknown, 1u);
  EXPECT_FALSE(t.map.edge(0, 2).pose);
}

TEST(LinkPose, APlaceSeenFromFartherBackIsLinkedWhereItsPoseCanBeMeasured) {
  Taught t;
  ASSERT_TRUE(t.a_pose);
  // The second traversal passed 0.6 m behind: the same view, the scene smaller than a link of
  // one pose allows.
  t.build(Pose2(-0.6, 0.1, 3 * kDeg));
  const std::map<int, CameraConfig> cameras = {{0, Taught::camera()}, {1, Taught::camera()}};
  const MapNode& a = t.map.node(0);
  const MapNode& b = t.map.node(2);
  ViewPlaceCheck one_pose(cameras);
  EXPECT_FALSE(one_pose.samePlace(t.map, a, t.images.get(a), b, t.images.get(b)));
  ParallaxLinkPose poser(t.images, cameras);
  ViewPlaceCheck posed(cameras, {}, &poser);
  EXPECT_TRUE(posed.samePlace(t.map, a, t.images.get(a), b, t.images.get(b)));
  // Measured, but farther than a link may join.
  ViewLinkOptions near;
  near.max_posed_offset = 0.5;
  ViewPlaceCheck strict(cameras, near, &poser);
  EXPECT_FALSE(strict.samePlace(t.map, a, t.images.get(a), b, t.images.get(b)));
}

}  // namespace
}  // namespace gnm
