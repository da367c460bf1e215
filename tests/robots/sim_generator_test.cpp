// Procedural worlds: deterministic by seed, bounded, connected, with a free start, and varied.
#include <gtest/gtest.h>

#include <set>

#include "core/errors.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/rng.h"
#include "robots/sim/world_generator.h"

namespace gnm::sim {
namespace {

std::uint64_t worldHash(const World& w) {
  std::uint64_t h = 0;
  w.solid().forEachOccupied([&](int i, int j, int k, std::uint32_t c) {
    h = mix64(h ^
              mix64((static_cast<std::uint64_t>(i) << 42) ^ (static_cast<std::uint64_t>(j) << 21) ^
                    static_cast<std::uint64_t>(k)) ^
              c);
  });
  const VoxelGrid& g = w.solid();
  for (int j = g.minIndex().y(); j < g.minIndex().y() + g.size().y(); ++j)
    for (int i = g.minIndex().x(); i < g.minIndex().x() + g.size().x(); ++i)
      h = mix64(h ^ w.groundAt(i, j));
  return h;
}

GeneratorOptions small(const std::string& s, std::uint64_t seed) {
  GeneratorOptions o;
  o.style = s;
  o.seed = seed;
  o.width = s == "campus" || s == "trail" ? 14 : 10;
  o.depth = 9;
  return o;
}

class EveryStyle : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryStyle, SameSeedSameWorldOtherSeedOtherWorld) {
  const World a = generateWorld(small(GetParam(), 5));
  const World b = generateWorld(small(GetParam(), 5));
  const World c = generateWorld(small(GetParam(), 6));
  EXPECT_EQ(worldHash(a), worldHash(b));
  EXPECT_NE(worldHash(a), worldHash(c));
}

TEST_P(EveryStyle, BoundedConnectedAndVaried) {
  const GeneratorOptions o = small(GetParam(), 2);
  const World w = generateWorld(o);
  const WorldBounds b = w.bounds();
  EXPECT_NEAR(b.min_x, 0, 1e-9);
  EXPECT_NEAR(b.min_y, 0, 1e-9);
  EXPECT_NEAR(b.max_x, o.width, 0.051);
  EXPECT_NEAR(b.max_y, o.depth, 0.051);
  EXPECT_GT(w.solidVoxelCount(), 1000u);
  EXPECT_GT(w.groundCellCount(), static_cast<std::size_t>(0.5 * o.width * o.depth / 0.0025));
  // A free start for a 0.3 m base, from which most of the free floor is reachable.
  const OccupancyMap m(w, BodyBand{0.05, 0.55});
  const auto start = m.freeStartPose(0.3);
  ASSERT_TRUE(start);
  const double r = 0.25;
  const cv::Mat geo = m.geodesicFrom(m.cellOf(start->x(), start->y()), r);
  int free = 0, reached = 0;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      const Eigen::Vector2d p = m.centreOf({x, y});
      if (m.clearance(p.x(), p.y()) < r) continue;
      ++free;
      reached += geo.at<float>(y, x) >= 0;
    }
  EXPECT_GT(free, 500);
  EXPECT_GT(reached, 0.8 * free) << GetParam() << ": reached " << reached << " of " << free;
  // Textures and landmarks: many distinct colours.
  std::set<std::uint32_t> colors;
  w.solid().forEachOccupied([&](int, int, int, std::uint32_t c) { colors.insert(c); });
  EXPECT_GT(colors.size(), 40u);
}

INSTANTIATE_TEST_SUITE_P(Styles, EveryStyle,
                         ::testing::Values(std::string("office"), std::string("corridors"),
                                           std::string("warehouse"), std::string("campus"),
                                           std::string("trail")),
                         [](const auto& info) { return info.param; });

TEST(WorldGenerator, StylesByNameAndBadOptions) {
  EXPECT_EQ(worldStyleNames().size(), 5u);
  for (const auto& n : worldStyleNames()) EXPECT_EQ(parseWorldStyle(n), n);
  try {
    parseWorldStyle("castle");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("office | corridors | warehouse | campus | trail"),
              std::string::npos);
  }
  GeneratorOptions o;
  o.width = 3;
  EXPECT_THROW(generateWorld(o), InputError);
  o.width = 10;
  o.resolution = 1.0;
  EXPECT_THROW(generateWorld(o), InputError);
}

}  // namespace
}  // namespace gnm::sim
