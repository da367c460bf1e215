#include "mapping/linker.h"

#include <gtest/gtest.h>

#include "mapping/localizer.h"
#include "tests/mapping/map_fixtures.h"

namespace gnm::test {
namespace {

TEST(Linker, LinksTwoTraversalsOfTheSameCorridorBothWaysWhereClose) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 10, 2));
  const auto b = f.addTraversal(eastward(1, 0, 10, 2));  // interleaved, the same heading
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LinkerOptions opt;
  opt.threshold = 2.0;
  opt.top_k = 4;
  const LinkReport r = Linker(model, f.images, opt).link(f.map, emb);
  EXPECT_GT(r.added.size(), 0u);
  // a[i] (x = 2i) is one step behind b[i] (x = 2i + 1): a -> b linked, b -> a[i+1] linked too.
  EXPECT_TRUE(f.map.hasEdge(a[3], b[3]));
  EXPECT_TRUE(f.map.hasEdge(b[3], a[4]));
  EXPECT_FALSE(f.map.hasEdge(b[3], a[3]));  // behind: the model says far, each direction apart
  for (const auto& e : r.added) {
    EXPECT_EQ(e.kind, EdgeKind::kLinked);
    EXPECT_EQ(e.model, "fake");
    EXPECT_LT(e.distance, 2.0);
  }
  EXPECT_EQ(model.bad_contexts, 0u);
  EXPECT_LE(r.model_calls, f.map.nodeCount());  // one batched call per "from" node
}

// Says two nodes of different traversals show the same place when their images encode the
// same grid place and heading (a test double for policy's feature geometry).
class SamePixelPlace : public PlaceCheck {
 public:
  // Neighbours one grid step apart share the view too, less strongly.
  std::optional<double> samePlace(const TopoMap&, const MapNode&, const cv::Mat& a,
                                  const MapNode&, const cv::Mat& b) override {
    ++asked;
    const Place p = placeOf(a), q = placeOf(b);
    if (p.y != q.y || p.heading != q.heading || std::abs(p.x - q.x) > 1) return std::nullopt;
    return p.x == q.x ? 2.0 : 1.0;
  }
  int asked = 0;
};

TEST(Linker, APlaceCheckLinksTraversalsTheModelScoresOverTheThreshold) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 8));
  const auto b = f.addTraversal(eastward(0, 0, 8));  // the same places, another day
  const auto c = f.addTraversal(eastward(0, 4, 8));  // a parallel corridor: never the same
  FakeDistanceModel model;
  model.noise = 5.0f;  // every prediction over the threshold: the model alone links nothing
  NodeEmbeddings emb(model, f.map, f.images);
  EXPECT_TRUE(Linker(model, f.images).link(f.map, emb).added.empty());
  SamePixelPlace place;
  const LinkReport r = Linker(model, f.images, LinkerOptions{}, &place).link(f.map, emb);
  EXPECT_GT(place.asked, 0);
  ASSERT_FALSE(r.added.empty());
  EXPECT_EQ(r.by_place, r.added.size());
  for (const auto& e : r.added) {
    const Place p = placeOf(f.images.get(f.map.node(e.from)));
    const Place q = placeOf(f.images.get(f.map.node(e.to)));
    EXPECT_TRUE(p.x == q.x && p.y == q.y) << e.from << " -> " << e.to;
    EXPECT_GE(e.distance, 5.0);  // the model's own distance is the edge's cost
  }
  EXPECT_TRUE(f.map.hasEdge(a[3], b[3]) && f.map.hasEdge(b[3], a[3]));  // the corresponding pair
  EXPECT_FALSE(f.map.hasEdge(a[3], b[4]));  // a neighbour sees the place too, less well
  for (NodeId id : c)
    for (const MapEdge* e : f.map.outEdges(id)) EXPECT_EQ(f.map.node(e->to).traversal, 2);
}

TEST(Linker, AModelLinkOneWayLeavesTheOtherWayToThePlaceCheck) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 8));
  const auto b = f.addTraversal(eastward(0, 0, 8));
  // The model linked a -> b at one place, and never b -> a.
  f.map.addEdge({a[3], b[3], 1.0, EdgeKind::kLinked, "fake"});
  FakeDistanceModel model;
  model.noise = 5.0f;
  NodeEmbeddings emb(model, f.map, f.images);
  SamePixelPlace place;
  Linker(model, f.images, LinkerOptions{}, &place).link(f.map, emb);
  // Near a[3] the model already leads to b: no more of that direction there...
  EXPECT_FALSE(f.map.hasEdge(a[4], b[4]));
  // ...but nothing leads back, so the place check's corresponding pair does.
  EXPECT_TRUE(f.map.hasEdge(b[3], a[3]));
}

TEST(Linker, CrossingTraversalsAreLinkedOnlyWhereThePredictionIsShort) {
  FakeMap f;
  const auto east = f.addTraversal(eastward(0, 10, 20));
  const auto north = f.addTraversal(northward(10, 0, 20));
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  Linker(model, f.images, LinkerOptions{}).link(f.map, emb);
  // Headings differ everywhere, so the fake model never links them.
  for (const auto& [key, e] : f.map.edges())
    EXPECT_EQ(f.map.node(e.from).traversal, f.map.node(e.to).traversal);
}

TEST(Linker, CandidatesComeFromEmbeddingsAndOdometryNotAllPairs) {
  FakeMap f;
  f.addTraversal(eastward(0, 0, 30));
  f.addTraversal(eastward(0, 5, 30));
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LinkerOptions opt;
  opt.top_k = 3;
  opt.odometry_radius = 1.5;
  opt.batch = 2;
  Linker linker(model, f.images, opt);
  emb.computeAll();
  const auto pairs = linker.candidates(f.map, emb);
  const std::size_t n = f.map.nodeCount();
  EXPECT_LT(pairs.size(), n * (n - 1) / 8);
  const LinkReport r = linker.link(f.map, emb);
  EXPECT_LE(model.max_batch, 2u);
  EXPECT_EQ(r.scored, model.pairs);
}

// A loop that drives the same stretch eastward twice: y = 0 from x = 0 to 7, round the block,
// then y = 0 again.
std::vector<Place> loopTwice() {
  std::vector<Place> p = eastward(0, 0, 8);
  for (int y = 1; y <= 4; ++y) p.push_back({7, y, 1});
  for (int x = 6; x >= 0; --x) p.push_back({x, 4, 2});
  for (int y = 3; y >= 1; --y) p.push_back({0, y, 3});
  for (const Place& q : eastward(0, 0, 8)) p.push_back(q);
  return p;
}

TEST(Linker, ClosesLoopsWithinATraversalButLeavesTheChainToItself) {
  FakeMap f;
  const auto a = f.addTraversal(loopTwice());  // a[0..7] first pass, a[22..29] second
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LinkerOptions opt;
  opt.threshold = 1.5;
  opt.odometry_radius = 1.5;
  Linker linker(model, f.images, opt);
  emb.computeAll();
  for (const auto& [x, y] : linker.candidates(f.map, emb))
    EXPECT_GE(std::abs(f.map.node(x).time - f.map.node(y).time), opt.min_revisit_seconds)
        << x << " " << y;
  linker.link(f.map, emb);
  EXPECT_TRUE(f.map.hasEdge(a[2], a[25]));  // first pass x = 2 -> second pass x = 3
  EXPECT_TRUE(f.map.hasEdge(a[24], a[3]));  // second pass x = 2 -> first pass x = 3
  EXPECT_FALSE(f.map.hasEdge(a[2], a[4]));  // the chain's business
}

TEST(Linker, NodesWithoutOdometryAreLinkedByObservationSimilarity) {
  FakeMap f;
  const auto a = f.addTraversal(loopTwice());
  for (NodeId id : a) f.map.setOdometry(id, std::nullopt);
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LinkerOptions opt;
  opt.threshold = 1.5;
  Linker(model, f.images, opt).link(f.map, emb);
  EXPECT_TRUE(f.map.hasEdge(a[2], a[25]));
  EXPECT_TRUE(f.map.hasEdge(a[24], a[3]));
}

}  // namespace
}  // namespace gnm::test

namespace gnm::test {
namespace {

TEST(Linker, AModelWithoutEmbeddingsFallsBackToOdometryNeighbours) {
  FakeMap f;
  const auto a = f.addTraversal(loopTwice());
  NoEmbeddingModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LinkerOptions opt;
  opt.threshold = 1.5;
  opt.odometry_radius = 1.5;
  const LinkReport r = Linker(model, f.images, opt).link(f.map, emb);
  EXPECT_TRUE(f.map.hasEdge(a[2], a[25]));
  EXPECT_GT(r.added.size(), 0u);
}

}  // namespace
}  // namespace gnm::test
