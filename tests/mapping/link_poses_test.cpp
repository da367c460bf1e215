// poseLinks (each link between traversals one pose, both ways) and traversalAlignment (the
// traversals' odometry frames joined through those poses), with a test double estimator.
#include "mapping/link_poses.h"

#include <gtest/gtest.h>

namespace gnm {
namespace {

// Says where the other node is from the nodes' true poses, which the test knows.
class KnownPoses : public LinkPoseEstimator {
 public:
  std::map<NodeId, Pose2> truth;
  int asked = 0;
  std::optional<EdgePose> estimate(const TopoMap&, NodeId from, NodeId to) override {
    ++asked;
    if (!truth.count(from) || !truth.count(to)) return std::nullopt;
    return EdgePose{truth.at(from).relative(truth.at(to)), 0.05, 0.01};
  }
};

// Traversal t: three nodes 1 m apart along its own odometry's x axis, laid in the world at
// `origin`; odometry frames start at the traversal's first node.
void addTraversal(TopoMap& map, int t, const Pose2& origin, KnownPoses& poses) {
  for (int k = 0; k < 3; ++k) {
    MapNode n;
    n.id = 10 * t + k;
    n.image = "images/" + std::to_string(n.id) + ".png";
    n.time = k;
    n.traversal = t;
    n.odometry = Pose2(1.0 * k, 0, 0);
    map.addNode(n);
    poses.truth[n.id] = origin * *n.odometry;
    if (k > 0) map.addEdge({n.id - 1, n.id, 1.0, EdgeKind::kTemporal, ""});
  }
}

TEST(LinkPoses, EachLinkBetweenTraversalsGetsOnePoseAndItsInverse) {
  TopoMap map;
  KnownPoses poses;
  addTraversal(map, 0, Pose2(), poses);
  addTraversal(map, 1, Pose2(2.2, 0.3, 0.2), poses);
  map.addEdge({2, 10, 0.5, EdgeKind::kLinked, "m"});
  map.addEdge({10, 2, 0.7, EdgeKind::kLinked, "m"});
  map.addEdge({1, 11, 2.5, EdgeKind::kManual, ""});  // one way only
  const LinkPoseReport r = poseLinks(map, poses);
  EXPECT_EQ(r.asked, 2u);
  EXPECT_EQ(r.posed, 2u);
  EXPECT_EQ(poses.asked, 2);
  ASSERT_TRUE(map.edge(2, 10).pose && map.edge(10, 2).pose && map.edge(1, 11).pose);
  EXPECT_TRUE(map.edge(2, 10).pose->to_in_from.isApprox(
      poses.truth[2].relative(poses.truth[10]), 1e-9));
  EXPECT_TRUE((map.edge(2, 10).pose->to_in_from * map.edge(10, 2).pose->to_in_from)
                  .isApprox(Pose2(), 1e-9));
  EXPECT_FALSE(map.edge(0, 1).pose);
  EXPECT_EQ(poseLinks(map, poses).asked, 0u) << "posed links are not asked again";
  EXPECT_EQ(poseLinks(map, poses, /*redo=*/true).asked, 2u);
}

TEST(LinkPoses, TraversalsJoinedByPosedLinksShareOneFrame) {
  TopoMap map;
  KnownPoses poses;
  addTraversal(map, 0, Pose2(), poses);
  addTraversal(map, 1, Pose2(2.2, 0.3, 0.2), poses);
  addTraversal(map, 2, Pose2(-5, 4, 1.0), poses);  // joined by nothing
  map.addEdge({2, 10, 0.5, EdgeKind::kLinked, "m"});
  poseLinks(map, poses);
  const auto frames = traversalAlignment(map);
  ASSERT_TRUE(frames.count(0) && frames.count(1));
  EXPECT_FALSE(frames.count(2));
  for (NodeId id : {0, 1, 2, 10, 11, 12}) {
    const MapNode& n = map.node(id);
    EXPECT_TRUE((frames.at(n.traversal) * *n.odometry).isApprox(poses.truth[id], 1e-9)) << id;
  }
}

}  // namespace
}  // namespace gnm
