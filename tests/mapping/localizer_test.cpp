#include "mapping/localizer.h"

#include <gtest/gtest.h>

#include "tests/mapping/map_fixtures.h"

namespace gnm::test {
namespace {

std::vector<cv::Mat> contextAt(Place p, int length = 3) {
  std::vector<cv::Mat> c;
  for (int i = length - 1; i >= 0; --i) c.push_back(placeImage({p.x - i, p.y, p.heading}));
  return c;
}

// A model that adds a fixed per-node bias to the fake distances (to stage near-ties).
class BiasedModel : public FakeDistanceModel {
 public:
  std::map<std::pair<int, int>, float> bias;  // by node place (x, y)
  std::vector<float> distances(const std::vector<cv::Mat>& context,
                               const std::vector<cv::Mat>& goals) override {
    auto d = FakeDistanceModel::distances(context, goals);
    for (std::size_t i = 0; i < goals.size(); ++i) {
      const Place g = placeOf(goals[i]);
      if (auto it = bias.find({g.x, g.y}); it != bias.end()) d[i] += it->second;
    }
    return d;
  }
};

TEST(Localizer, FirstUpdateLocalisesGloballyThenScoresOnlyTheWindow) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 30));
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  Localizer loc(f.map, f.images, model, emb);
  auto r = loc.update(contextAt({10, 0, 0}));
  EXPECT_TRUE(r.relocalised);
  EXPECT_FALSE(r.lost);
  EXPECT_EQ(r.node, a[10]);
  const std::size_t calls = model.calls;
  r = loc.update(contextAt({11, 0, 0}));
  EXPECT_FALSE(r.relocalised);
  EXPECT_EQ(model.calls, calls + 1);  // one batched call over the window
  EXPECT_LE(r.scores.size(), 6u);     // 1 behind + the estimate + 4 ahead
  EXPECT_EQ(r.node, a[11]);           // 1 step better by the margin
}

TEST(Localizer, WindowFollowsThePlannedPath) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 20));
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  Localizer loc(f.map, f.images, model, emb);
  loc.setPath({a[5], a[6], a[7], a[8], a[9], a[10], a[11]});
  loc.setEstimate(a[6]);
  EXPECT_EQ(loc.window(), (std::vector<NodeId>{a[6], a[7], a[5], a[8], a[9], a[10]}));
  loc.setEstimate(a[10]);
  EXPECT_EQ(loc.window(), (std::vector<NodeId>{a[10], a[11], a[9]}));  // capped at the goal
}

TEST(Localizer, HysteresisStopsFlickerWhileStandingStill) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 20));
  BiasedModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LocalizerOptions opt;
  opt.switch_margin = 1.0;
  opt.switch_after = 3;
  Localizer loc(f.map, f.images, model, emb, opt);
  loc.setEstimate(a[8]);
  // Standing at x = 8 where the model's scores for nodes 8 and 9 alternate as near-ties, the
  // raw winner flips every frame; the estimate must not.
  int raw_changes = 0, estimate_changes = 0;
  NodeId last_raw = -1;
  for (int frame = 0; frame < 12; ++frame) {
    // Even frames: node 8 scores 0.8, node 9 0.3 (9 wins by 0.5, under the margin); odd
    // frames: 8 scores 0.0, 9 0.7 (8 wins).
    model.bias.clear();
    model.bias[{9, 0}] = frame % 2 ? -0.3f : -0.7f;
    model.bias[{8, 0}] = frame % 2 ? 0.0f : 0.8f;
    const auto r = loc.update(contextAt({8, 0, 0}));
    if (last_raw >= 0 && r.best != last_raw) ++raw_changes;
    last_raw = r.best;
    estimate_changes += r.switched ? 1 : 0;
  }
  EXPECT_GE(raw_changes, 10);
  EXPECT_EQ(estimate_changes, 0);
  EXPECT_EQ(loc.estimate(), a[8]);
}

TEST(Localizer, SwitchesAfterConsecutiveWinsOrAClearMargin) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 20));
  BiasedModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  LocalizerOptions opt;
  opt.switch_margin = 1.0;
  opt.switch_after = 3;
  Localizer loc(f.map, f.images, model, emb, opt);
  loc.setEstimate(a[8]);
  model.bias[{9, 0}] = -0.5f;  // 9: 0.5, 8: 0 -> still 8
  model.bias[{8, 0}] = 0.9f;   // 8: 0.9, 9: 0.5 -> 9 wins by 0.4 (< margin)
  EXPECT_EQ(loc.update(contextAt({8, 0, 0})).node, a[8]);
  EXPECT_EQ(loc.update(contextAt({8, 0, 0})).node, a[8]);
  const auto r = loc.update(contextAt({8, 0, 0}));  // third win in a row
  EXPECT_TRUE(r.switched);
  EXPECT_EQ(r.node, a[9]);
  // A clear margin switches at once: standing at 12, node 12 beats 9 by 3 steps.
  model.bias.clear();
  const auto m = loc.update(contextAt({12, 0, 0}));
  EXPECT_TRUE(m.switched);
  EXPECT_EQ(m.node, a[12]);
}

TEST(Localizer, RelocalisesWhenKidnapped) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 20));
  const auto b = f.addTraversal(northward(30, 0, 20));
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  Localizer loc(f.map, f.images, model, emb);
  loc.setEstimate(a[3]);
  // A global winner must win switch_after (3) updates in a row: a look-alike wins one.
  const auto first = loc.update(contextAt({30, 12, 1}));
  EXPECT_TRUE(first.relocalised);
  EXPECT_FALSE(first.lost);
  EXPECT_FALSE(first.switched);
  EXPECT_EQ(first.node, a[3]);
  loc.update(contextAt({30, 12, 1}));
  const auto r = loc.update(contextAt({30, 12, 1}));
  EXPECT_TRUE(r.relocalised);
  EXPECT_TRUE(r.switched);
  EXPECT_EQ(r.node, b[12]);
  // Somewhere the map has never been: lost, and the estimate stays.
  const auto lost = loc.update(contextAt({5, 30, 3}));
  EXPECT_TRUE(lost.lost);
  EXPECT_EQ(lost.node, b[12]);
}

TEST(Localizer, AClearWinnerAboveTheThresholdIsAPlaceWithALostMargin) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 20));
  BiasedModel model;
  for (int x = 0; x < 20; ++x) model.bias[{x, 0}] = 14.0f;  // a moved camera: all inflated
  NodeEmbeddings emb(model, f.map, f.images);
  LocalizerOptions absolute;
  Localizer strict(f.map, f.images, model, emb, absolute);
  strict.setEstimate(a[5]);
  EXPECT_TRUE(strict.update(contextAt({7, 0, 0})).lost);

  LocalizerOptions relative;
  relative.lost_margin = 2.0;
  Localizer loc(f.map, f.images, model, emb, relative);
  loc.setEstimate(a[5]);
  Localization r;
  for (int k = 0; k < 3; ++k) {
    r = loc.update(contextAt({7, 0, 0}));
    EXPECT_FALSE(r.lost);
  }
  EXPECT_EQ(r.node, a[7]);
  // Where the map has never been, nothing stands out: lost all the same.
  EXPECT_TRUE(loc.update(contextAt({5, 30, 3})).lost);
}

TEST(Localizer, LocalisesAGoalImageAtTheNodeBeforeIt) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 20, 2));  // nodes at even x
  const auto b = f.addTraversal(northward(30, 0, 10, 2));
  FakeDistanceModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  Localizer loc(f.map, f.images, model, emb);
  const GoalMatch g = loc.localizeImage(placeImage({13, 0, 0}));
  EXPECT_EQ(g.node, a[6]);  // x = 12, one step short of 13
  EXPECT_FLOAT_EQ(g.distance, 1.0f);
  EXPECT_EQ(loc.localizeImage(placeImage({30, 8, 1})).node, b[4]);
  // A node's own image is that node, whatever the model says.
  const GoalMatch own = loc.localizeImage(placeImage({12, 0, 0}));
  EXPECT_EQ(own.node, a[6]);
  EXPECT_EQ(own.distance, 0.0);
}

TEST(Localizer, AModelWithoutEmbeddingsRelocalisesByScoringEveryNode) {
  FakeMap f;
  const auto a = f.addTraversal(eastward(0, 0, 12));
  NoEmbeddingModel model;
  NodeEmbeddings emb(model, f.map, f.images);
  Localizer loc(f.map, f.images, model, emb);
  std::vector<cv::Mat> ctx(3, placeImage({7, 0, 0}));
  const auto r = loc.update(ctx);
  EXPECT_TRUE(r.relocalised);
  EXPECT_EQ(r.node, a[7]);
  EXPECT_EQ(r.scores.size(), 12u);
}

}  // namespace
}  // namespace gnm::test
