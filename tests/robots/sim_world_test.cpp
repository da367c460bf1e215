// Worlds: the brick grid, OctoMap files (.ot with colours, .bt shaded by height), bad files.
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>

#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "robots/sim/occupancy_map.h"
#include "robots/sim/world.h"
#include "robots/sim/world_generator.h"
#include "tests/robots/sim_test_worlds.h"
#include "tests/support/run_gnm.h"

namespace gnm::sim {
namespace {

using gnm::test::tempDir;

TEST(VoxelGrid, SetGetCountAndMasksAgree) {
  VoxelGrid g(0.05, Eigen::Vector3i(-10, -5, 0), Eigen::Vector3i(20, 13, 9));
  EXPECT_EQ(g.bricks(), Eigen::Vector3i(5, 4, 3));
  EXPECT_FALSE(occupied(g.get(0, 0, 0)));
  EXPECT_TRUE(g.set(-10, -5, 0, rgb(1, 2, 3)));
  EXPECT_TRUE(g.set(9, 7, 8, rgb(4, 5, 6)));
  EXPECT_FALSE(g.set(10, 0, 0, rgb(1, 1, 1))) << "outside the grid";
  EXPECT_EQ(g.get(-10, -5, 0), rgb(1, 2, 3));
  EXPECT_EQ(g.get(9, 7, 8), rgb(4, 5, 6));
  EXPECT_EQ(g.occupiedCount(), 2u);
  g.set(9, 7, 8, rgb(7, 7, 7));
  EXPECT_EQ(g.occupiedCount(), 2u) << "recolouring keeps the count";
  g.set(9, 7, 8, kEmpty);
  EXPECT_EQ(g.occupiedCount(), 1u);
  EXPECT_EQ(g.topInColumn(-10, -5, 0, 8), 0);
  EXPECT_EQ(g.topInColumn(9, 7, 0, 8), -1);
  int n = 0;
  g.forEachOccupied([&](int i, int j, int k, std::uint32_t c) {
    EXPECT_EQ(Eigen::Vector3i(i, j, k), Eigen::Vector3i(-10, -5, 0));
    EXPECT_EQ(c, rgb(1, 2, 3));
    ++n;
  });
  EXPECT_EQ(n, 1);
  // The mask bit of every set voxel is set, and only those.
  const std::int32_t b = g.brickTable()[0];
  ASSERT_GE(b, 0);
  EXPECT_EQ(g.brickMask(b)[0], 1u);
}

// Every solid voxel and ground column of two worlds, compared.
void expectSameWorld(const World& a, const World& b) {
  ASSERT_EQ(a.solidVoxelCount(), b.solidVoxelCount());
  ASSERT_EQ(a.groundCellCount(), b.groundCellCount());
  EXPECT_DOUBLE_EQ(a.resolution(), b.resolution());
  std::size_t checked = 0;
  a.solid().forEachOccupied([&](int i, int j, int k, std::uint32_t c) {
    if (b.solid().get(i, j, k) != c) ADD_FAILURE() << "voxel " << i << "," << j << "," << k;
    ++checked;
  });
  EXPECT_EQ(checked, a.solidVoxelCount());
  const VoxelGrid& g = a.solid();
  for (int j = g.minIndex().y(); j < g.minIndex().y() + g.size().y(); ++j)
    for (int i = g.minIndex().x(); i < g.minIndex().x() + g.size().x(); ++i)
      if (occupied(a.groundAt(i, j)) && a.groundAt(i, j) != b.groundAt(i, j))
        ADD_FAILURE() << "ground " << i << "," << j;
}

TEST(World, OtRoundTripKeepsEveryVoxelAndColour) {
  GeneratorOptions o;
  o.style = "office";
  o.seed = 3;
  o.width = 8;
  o.depth = 7;
  const World w = generateWorld(o);
  const auto dir = tempDir("sim_world_ot");
  const std::string path = (dir / "w.ot").string();
  w.save(path);
  const World back = World::load(path);
  expectSameWorld(w, back);
  EXPECT_EQ(back.fileVoxelCount(),
            w.solidVoxelCount() + w.groundCellCount() * World::kGroundLayers);
  EXPECT_EQ(back.name(), "w.ot");
  // The file is an ordinary ColorOcTree that OctoMap itself reads, colours included.
  std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(path));
  auto* ct = dynamic_cast<octomap::ColorOcTree*>(t.get());
  ASSERT_NE(ct, nullptr);
  bool found = false;
  w.solid().forEachOccupied([&](int i, int j, int k, std::uint32_t c) {
    if (found) return;
    const auto* n = ct->search((i + 0.5) * w.resolution(), (j + 0.5) * w.resolution(),
                               (k + 0.5) * w.resolution());
    ASSERT_NE(n, nullptr);
    EXPECT_TRUE(ct->isNodeOccupied(n));
    EXPECT_EQ(rgb(n->getColor().r, n->getColor().g, n->getColor().b), c);
    found = true;
  });
}

TEST(World, BtLoadsShadedByHeight) {
  // A column 2 m tall: a .bt has no colours, so voxels are coloured by their height.
  const World w = test::boxWorld({0, 0, 0, 0.2, 0.2, 2.0}, test::kWallRed, -1, -1, 1, 1, 2.0, true);
  const auto dir = tempDir("sim_world_bt");
  const std::string path = (dir / "w.bt").string();
  w.save(path);
  const World back = World::load(path);
  ASSERT_EQ(back.solidVoxelCount(), w.solidVoxelCount());
  const std::uint32_t low = back.solid().get(0, 0, 0), high = back.solid().get(0, 0, 39);
  EXPECT_TRUE(occupied(low));
  EXPECT_TRUE(occupied(high));
  EXPECT_NE(low, high);
  EXPECT_NE(low, test::kWallRed) << "colours are not kept in a .bt";
  EXPECT_EQ(back.solid().get(0, 0, 5), back.solid().get(3, 3, 5)) << "same height, same colour";
  EXPECT_GT(back.groundCellCount(), 0u) << "below-ground voxels still make ground";
}

TEST(World, MissingFileIsANamedInputError) {
  try {
    World::load("/nonexistent/world.ot");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/world.ot"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}

TEST(World, CorruptFilesAreNamedInputErrors) {
  const auto dir = tempDir("sim_world_corrupt");
  struct Case {
    const char* name;
    std::string bytes;
    const char* says;
  };
  const World w = test::boxWorld({0, 0, 0, 1, 1, 1});
  const std::string good = (dir / "good.ot").string();
  w.save(good);
  std::ifstream in(good, std::ios::binary);
  const std::string full((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::vector<Case> cases = {
      {"text.ot", "hello world\n", "not an OctoMap file"},
      {"empty.ot", "", "empty file"},
      {"truncated.ot", full.substr(0, full.size() / 2), "truncated"},
      {"badtype.ot", "# Octomap OcTree file\nid CountingOcTree\nsize 1\nres 0.05\ndata\n",
       "unsupported tree type"},
      {"nores.ot", "# Octomap OcTree file\nid ColorOcTree\nsize 1\ndata\n", "res"},
      {"deep.ot",
       "# Octomap OcTree file\nid ColorOcTree\nsize 40\nres 0.05\ndata\n" +
           std::string(40 * 8, '\x01'),
       "nests deeper"},
      {"extra.ot", full + "garbage", "unexpected bytes"},
      {"deep.bt",
       "# Octomap OcTree binary file\nid OcTree\nsize 40\nres 0.05\ndata\n" +
           std::string(80, '\x03'),
       "nests deeper"},
      {"short.bt", "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.05\ndata\n\x0f",
       "truncated"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string p = (dir / c.name).string();
    gnm::test::writeFile(p, c.bytes);
    try {
      World::load(p);
      ADD_FAILURE() << "loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    }
  }
}

TEST(OccupancyMap, ClearanceAndStartPoses) {
  // A 0.2 m wall at x in [1, 1.2): clearance at x is the distance to the wall's near face.
  const World w = test::boxWorld({1.0, -6, 0, 1.2, 6, 1.0});
  const OccupancyMap m(w, BodyBand{});
  EXPECT_NEAR(m.clearance(0.0, 0.0), 1.0, 0.03);
  EXPECT_NEAR(m.clearance(0.5, 2.0), 0.5, 0.03);
  EXPECT_EQ(m.clearance(1.1, 0.0), 0.0);
  EXPECT_EQ(m.clearance(50.0, 0.0), 0.0) << "outside the world";
  EXPECT_TRUE(m.discFree(0.0, 0.0, 0.5));
  EXPECT_FALSE(m.discFree(0.9, 0.0, 0.2));
  // Voxels above the body band are no obstacle: a shelf at 1.5 m.
  const World shelf = test::boxWorld({-1, -1, 1.5, 1, 1, 1.6});
  EXPECT_GT(OccupancyMap(shelf, BodyBand{0.05, 0.5}).clearance(0, 0), 3.0);
  EXPECT_EQ(OccupancyMap(shelf, BodyBand{0.05, 2.0}).clearance(0, 0), 0.0);
  const auto start = m.freeStartPose(0.3);
  ASSERT_TRUE(start);
  EXPECT_GE(m.clearance(start->x(), start->y()), 0.3);
}

}  // namespace
}  // namespace gnm::sim
