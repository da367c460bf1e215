#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robots/sim/voxel_grid.h"

namespace octomap {
class ColorOcTree;
}

namespace gnm::sim {

// The xy box a world covers and the height of its tallest voxel (metres).
struct WorldBounds {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0, max_z = 0;
  double width() const { return max_x - min_x; }
  double depth() const { return max_y - min_y; }
};

// A world for the simulator: an OctoMap read once into a brick grid (see VoxelGrid) for
// rendering and occupancy queries.
//
// The ground is z = 0. Voxels below it (generated worlds store 4 layers there) are not obstacles:
// they give the ground its colour, kept as one colour per column (the topmost below-zero voxel)
// and drawn on the ground plane by the renderer. Everything at z >= 0 is solid.
//
// Files: `.ot` ColorOcTree (colours kept) or OcTree, and `.bt` OcTree, which has no colours and
// is shaded by height. Occupancy is OctoMap's: a leaf is solid when its probability is above the
// tree's threshold; unknown space is free.
class World {
 public:
  // Voxels written below the ground by save(), so that the ground's colour survives a round trip
  // (4 layers: 2x2x2 and 4x4x4 blocks of one colour are pruned into single octree nodes).
  static constexpr int kGroundLayers = 4;

  // `solid` holds the voxels at z >= 0 (its min z index must be >= 0); `ground` one packed colour
  // per xy column of `solid` (x fastest; kEmpty where there is no ground voxel).
  World(VoxelGrid solid, std::vector<std::uint32_t> ground, std::string name);

  // Reads a world file; InputError naming the file for a missing, unreadable, corrupt or
  // unsupported one.
  static World load(const std::string& path);
  static std::shared_ptr<const World> loadShared(const std::string& path);
  // Writes a `.ot` ColorOcTree (or a `.bt` occupancy-only tree, by extension).
  void save(const std::string& path) const;
  // The world as an OctoMap ColorOcTree (occupied leaves at the clamping maximum, pruned only
  // where children share a colour), as save() writes it. Baseline for benchmarks.
  std::unique_ptr<octomap::ColorOcTree> toOcTree() const;

  const std::string& name() const { return name_; }
  double resolution() const { return solid_.resolution(); }
  const VoxelGrid& solid() const { return solid_; }
  WorldBounds bounds() const;
  bool insideXY(double x, double y) const;
  // Voxels as stored in the file it came from (solid plus every below-ground voxel).
  std::size_t fileVoxelCount() const { return file_voxels_; }
  std::size_t solidVoxelCount() const { return solid_.occupiedCount(); }
  std::size_t groundCellCount() const;

  // The ground colour of column (i, j) (global voxel indices), kEmpty outside or where none.
  std::uint32_t groundAt(int i, int j) const {
    const int lx = i - solid_.minIndex().x(), ly = j - solid_.minIndex().y();
    if (lx < 0 || ly < 0 || lx >= solid_.size().x() || ly >= solid_.size().y()) return kEmpty;
    return ground_[static_cast<std::size_t>(ly) * solid_.size().x() + lx];
  }
  // Whether the point (metres) is inside a solid voxel.
  bool solidAt(const Eigen::Vector3d& p) const;

 private:
  VoxelGrid solid_;
  std::vector<std::uint32_t> ground_;
  std::string name_;
  std::size_t file_voxels_ = 0;
};

}  // namespace gnm::sim
