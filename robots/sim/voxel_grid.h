#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "robots/sim/color.h"

namespace gnm::sim {

// A voxel world as the simulator queries it: a dense coarse table of 4x4x4 bricks over the
// world's box, and, for the bricks that hold anything, the 64 packed colours of their voxels
// (see color.h) and a 64-bit occupancy mask. The coarse table lets a ray skip empty space a brick
// at a time; the bricks keep memory proportional to surface, not volume.
//
// Voxel (i, j, k) is the cube [i, i+1) x [j, j+1) x [k, k+1) times the resolution, so its centre
// is ((i + 0.5) * res, ...): exactly OctoMap's key grid (key = index + 32768).
class VoxelGrid {
 public:
  static constexpr int kBrickBits = 2;
  static constexpr int kBrick = 1 << kBrickBits;  // voxels per brick side
  static constexpr int kBrickVoxels = kBrick * kBrick * kBrick;
  static constexpr int kMaskWords = (kBrickVoxels + 63) / 64;

  VoxelGrid() = default;
  // A grid over voxels [min, min + size) on each axis.
  VoxelGrid(double resolution, const Eigen::Vector3i& min_index, const Eigen::Vector3i& size);

  double resolution() const { return res_; }
  const Eigen::Vector3i& minIndex() const { return min_; }
  const Eigen::Vector3i& size() const { return size_; }
  const Eigen::Vector3i& bricks() const { return bricks_; }
  bool empty() const { return size_.minCoeff() <= 0; }

  // Index of the voxel containing a coordinate (metres) along one axis.
  int indexOf(double metres) const;
  double centreOf(int index) const { return (index + 0.5) * res_; }

  bool contains(int i, int j, int k) const {
    return i >= min_.x() && j >= min_.y() && k >= min_.z() && i < min_.x() + size_.x() &&
           j < min_.y() + size_.y() && k < min_.z() + size_.z();
  }
  // The packed colour of a voxel; kEmpty when free or outside the grid.
  std::uint32_t get(int i, int j, int k) const;
  // Sets a voxel (kEmpty frees it); returns false, changing nothing, outside the grid.
  bool set(int i, int j, int k, std::uint32_t color);

  // Occupied voxels (a count of set voxels, kept up to date by set()).
  std::size_t occupiedCount() const { return occupied_; }
  std::size_t brickCount() const { return data_.size() / kBrickVoxels; }
  std::size_t memoryBytes() const {
    return table_.size() * 4 + data_.size() * 4 + masks_.size() * 8;
  }

  // For the renderer's traversal, in grid-local coordinates (voxel (min) is local (0, 0, 0)):
  // the brick table (bricks().x() fastest, -1 for an empty brick) and a brick's 512 voxels
  // (local x fastest, then y, then z: slot = (z * kBrick + y) * kBrick + x).
  const std::int32_t* brickTable() const { return table_.data(); }
  const std::uint32_t* brickVoxels(std::int32_t brick) const {
    return data_.data() + static_cast<std::size_t>(brick) * kBrickVoxels;
  }
  // A brick's occupancy: bit (slot & 63) of word (slot >> 6), slot as for brickVoxels(); the
  // traversal tests these and reads a colour only for the voxel it hits.
  const std::uint64_t* brickMask(std::int32_t brick) const {
    return masks_.data() + static_cast<std::size_t>(brick) * kMaskWords;
  }
  static int voxelSlot(int lx, int ly, int lz) {
    return ((lz & (kBrick - 1)) << (2 * kBrickBits)) | ((ly & (kBrick - 1)) << kBrickBits) |
           (lx & (kBrick - 1));
  }

  // Calls f(i, j, k, colour) for every occupied voxel, brick by brick.
  template <typename F>
  void forEachOccupied(F&& f) const {
    for (int bz = 0; bz < bricks_.z(); ++bz)
      for (int by = 0; by < bricks_.y(); ++by)
        for (int bx = 0; bx < bricks_.x(); ++bx) {
          const std::int32_t b =
              table_[(static_cast<std::size_t>(bz) * bricks_.y() + by) * bricks_.x() + bx];
          if (b < 0) continue;
          const std::uint32_t* v = brickVoxels(b);
          for (int n = 0; n < kBrickVoxels; ++n) {
            if (!occupied(v[n])) continue;
            const int lx = n & (kBrick - 1), ly = (n >> kBrickBits) & (kBrick - 1),
                      lz = n >> (2 * kBrickBits);
            f(min_.x() + bx * kBrick + lx, min_.y() + by * kBrick + ly, min_.z() + bz * kBrick + lz,
              v[n]);
          }
        }
  }

  // True if any voxel of the column (i, j) with index in [k0, k1] is occupied.
  bool anyInColumn(int i, int j, int k0, int k1) const;
  // The highest occupied voxel index of column (i, j) in [k0, k1], or k0 - 1 if none.
  int topInColumn(int i, int j, int k0, int k1) const;

 private:
  std::size_t brickSlot(int lx, int ly, int lz) const {
    return (static_cast<std::size_t>(lz >> kBrickBits) * bricks_.y() + (ly >> kBrickBits)) *
               bricks_.x() +
           (lx >> kBrickBits);
  }
  double res_ = 0.05;
  Eigen::Vector3i min_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i bricks_ = Eigen::Vector3i::Zero();
  std::vector<std::int32_t> table_;
  std::vector<std::uint32_t> data_;
  std::vector<std::uint64_t> masks_;
  std::size_t occupied_ = 0;
};

}  // namespace gnm::sim
