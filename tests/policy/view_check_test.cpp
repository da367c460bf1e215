// ViewCheck and GoalVoucher on simulator renderings: a route of map views through a generated
// office, photos taken near it, turned, nearer, farther and elsewhere.
#include "policy/view_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "core/errors.h"
#include "mapping/localizer.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"
#include "policy/goal_voucher.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/renderer.h"
#include "robots/sim/world_generator.h"

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A model that says every photo is 8 steps from every node: unsure, so that geometry decides.
class UnsureModel : public DistanceModel {
 public:
  int contextLength() const override { return 2; }
  std::string name() const override { return "unsure"; }
  std::vector<float> distances(const std::vector<cv::Mat>&,
                               const std::vector<cv::Mat>& goals) override {
    return std::vector<float>(goals.size(), 8.0f);
  }
  std::vector<float> embedding(const std::vector<cv::Mat>&) override { return {}; }
};

struct Office {
  static sim::World generated() {
    sim::GeneratorOptions g;
    g.style = "office";
    g.seed = 21;
    return sim::generateWorld(g);
  }
  Office() : world(generated()), occupancy(world, sim::BodyBand{}), renderer(world, camera()) {
    for (double margin = 0.3; margin < 3 && !start; margin += 0.1) {
      const auto p = occupancy.freeStartPose(0.35, margin);
      if (p && occupancy.freeRun(p->x(), p->y(), p->yaw(), 0.3, 4.0) >= 3.0) start = p;
    }
  }
  static CameraConfig camera() {
    CameraConfig cam;
    cam.mount_height = 0.45;
    return cam;
  }
  // The pose `along` metres ahead of the start, offset by `local` in its frame.
  Pose2 at(double along, const Pose2& local = Pose2(0, 0, 0)) const {
    return *start * Pose2(along, 0, 0) * local;
  }
  // A free pose at least `apart` metres from every pose of the route, facing its longest run.
  std::optional<Pose2> elsewhere(double apart) const {
    for (double y = -20; y < 20; y += 0.5)
      for (double x = -20; x < 20; x += 0.5) {
        if (!occupancy.discFree(x, y, 0.6)) continue;
        bool far = true;
        for (double a = 0; a <= 3.0 && far; a += 0.3)
          far = (at(a).translation() - Eigen::Vector2d(x, y)).norm() >= apart;
        if (!far) continue;
        double best_yaw = 0, best_run = 0;
        for (double yaw = 0; yaw < 2 * std::numbers::pi; yaw += std::numbers::pi / 4) {
          const double run = occupancy.freeRun(x, y, yaw, 0.3, 5.0);
          if (run > best_run) best_run = run, best_yaw = yaw;
        }
        if (best_run >= 2.0) return Pose2(x, y, best_yaw);
      }
    return std::nullopt;
  }

  const sim::World world;
  const sim::OccupancyMap occupancy;
  const sim::Renderer renderer;
  std::optional<Pose2> start;
};

TEST(ViewCheck, TheSamePlaceTurnedOrAStepNearerIsTheSamePlaceAndMetresBackIsNot) {
  const Office office;
  ASSERT_TRUE(office.start.has_value());
  const FeatureMatcher matcher(Office::camera());
  const ViewCheck views(matcher);
  const cv::Mat target = office.renderer.render(office.at(1.0));

  const ViewComparison same = views.compare(target, target);
  EXPECT_TRUE(same.same_place) << same.str();
  EXPECT_NEAR(same.yaw, 0.0, 1e-9);
  EXPECT_NEAR(same.scale, 1.0, 1e-9);

  const ViewComparison turned =
      views.compare(office.renderer.render(office.at(1.0, Pose2(0, 0, 12 * kDeg))), target);
  EXPECT_TRUE(turned.same_place) << turned.str();
  EXPECT_NEAR(turned.yaw, -12 * kDeg, 3 * kDeg) << turned.str();  // turn right to face it

  const ViewComparison nearer = views.compare(office.renderer.render(office.at(1.3)), target);
  EXPECT_TRUE(nearer.same_place) << nearer.str();
  EXPECT_GT(nearer.scale, 1.0) << nearer.str();

  const ViewComparison back = views.compare(office.renderer.render(office.at(-1.5)), target);
  EXPECT_FALSE(back.same_place) << back.str();

  const auto other = office.elsewhere(4.0);
  ASSERT_TRUE(other.has_value());
  const ViewComparison away = views.compare(office.renderer.render(*other), target);
  EXPECT_FALSE(away.same_place) << away.str();

  const cv::Mat blank(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
  const ViewComparison bare = views.compare(blank, target);
  EXPECT_FALSE(bare.textured);
  EXPECT_FALSE(bare.same_place);
}

// A map of one traversal along the route, nodes 0.3 m apart, plus (optionally) a second
// traversal that repeats the first's images with no edge between them.
struct RouteMap {
  RouteMap(const Office& office, bool twice) {
    for (int t = 0; t < (twice ? 2 : 1); ++t) {
      NodeId previous = -1;
      for (int k = 0; k <= 10; ++k) {
        MapNode n;
        n.id = map.nextNodeId();
        n.traversal = t;
        n.image = "images/" + std::to_string(n.id) + ".png";
        n.odometry = Pose2(0.3 * k, 0, 0);
        n.time = k;
        map.addNode(n);
        images.put(map.node(n.id), office.renderer.render(office.at(0.3 * k)));
        if (previous >= 0) map.addEdge({previous, n.id, 1.0, EdgeKind::kTemporal, "unsure"});
        previous = n.id;
      }
    }
  }
  TopoMap map;
  NodeImages images;
};

TEST(GoalVoucher, VouchesForAPhotoNearTheRouteRefusesOneFromElsewhereAndNamesTwoPlaces) {
  const Office office;
  ASSERT_TRUE(office.start.has_value());
  const FeatureMatcher matcher(Office::camera());
  const ViewCheck views(matcher);
  UnsureModel model;

  RouteMap once(office, false);
  NodeEmbeddings embeddings(model, once.map, once.images);
  Localizer localizer(once.map, once.images, model, embeddings);
  GoalVoucher voucher(once.map, once.images, model, localizer, views);
  // A photo 0.1 m beside node 5's pose and turned 10 degrees: node 5 or a neighbour.
  const GoalVouch near =
      voucher.vouch(office.renderer.render(office.at(1.5, Pose2(0.05, 0.1, 10 * kDeg))));
  EXPECT_EQ(near.verdict, GoalVouch::Verdict::kVouched) << near.explain(once.map);
  EXPECT_NEAR(static_cast<double>(near.node), 5.0, 2.0) << near.explain(once.map);

  const auto other = office.elsewhere(4.0);
  ASSERT_TRUE(other.has_value());
  const GoalVouch absent = voucher.vouch(office.renderer.render(*other));
  EXPECT_EQ(absent.verdict, GoalVouch::Verdict::kAbsent) << absent.explain(once.map);
  EXPECT_NE(absent.explain(once.map).find("matches no place in the map"), std::string::npos);

  // The same place in two traversals that nothing links: two places as far as the map knows.
  RouteMap twice(office, true);
  NodeEmbeddings twice_embeddings(model, twice.map, twice.images);
  Localizer twice_localizer(twice.map, twice.images, model, twice_embeddings);
  GoalVoucher twice_voucher(twice.map, twice.images, model, twice_localizer, views);
  const cv::Mat photo = office.renderer.render(office.at(1.5, Pose2(0.05, 0.1, 10 * kDeg)));
  const GoalVouch two = twice_voucher.vouch(photo);
  EXPECT_EQ(two.verdict, GoalVouch::Verdict::kAmbiguous) << two.explain(twice.map);
  EXPECT_NE(two.explain(twice.map).find("two places"), std::string::npos);
  // Linked where they share the place, they are one.
  for (NodeId k = 0; k <= 10; ++k) twice.map.addEdge({k, k + 11, 0.0, EdgeKind::kLinked, "unsure"});
  const GoalVouch linked = twice_voucher.vouch(photo);
  EXPECT_EQ(linked.verdict, GoalVouch::Verdict::kVouched) << linked.explain(twice.map);
}

}  // namespace
}  // namespace gnm
