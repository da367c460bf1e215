#include "robots/sim/voxel_grid.h"

#include <cmath>
#include <stdexcept>

namespace gnm::sim {

VoxelGrid::VoxelGrid(double resolution, const Eigen::Vector3i& min_index,
                     const Eigen::Vector3i& size)
    : res_(resolution), min_(min_index), size_(size.cwiseMax(0)) {
  if (!(resolution > 0)) throw std::invalid_argument("VoxelGrid: resolution must be > 0");
  for (int a = 0; a < 3; ++a) bricks_[a] = (size_[a] + kBrick - 1) / kBrick;
  table_.assign(static_cast<std::size_t>(bricks_.x()) * bricks_.y() * bricks_.z(), -1);
}

int VoxelGrid::indexOf(double metres) const { return static_cast<int>(std::floor(metres / res_)); }

std::uint32_t VoxelGrid::get(int i, int j, int k) const {
  if (!contains(i, j, k)) return kEmpty;
  const int lx = i - min_.x(), ly = j - min_.y(), lz = k - min_.z();
  const std::int32_t b = table_[brickSlot(lx, ly, lz)];
  if (b < 0) return kEmpty;
  return data_[static_cast<std::size_t>(b) * kBrickVoxels + voxelSlot(lx, ly, lz)];
}

bool VoxelGrid::set(int i, int j, int k, std::uint32_t color) {
  if (!contains(i, j, k)) return false;
  const int lx = i - min_.x(), ly = j - min_.y(), lz = k - min_.z();
  std::int32_t& b = table_[brickSlot(lx, ly, lz)];
  if (b < 0) {
    if (!occupied(color)) return true;
    b = static_cast<std::int32_t>(data_.size() / kBrickVoxels);
    data_.resize(data_.size() + kBrickVoxels, kEmpty);
    masks_.resize(masks_.size() + kMaskWords, 0);
  }
  std::uint32_t& v = data_[static_cast<std::size_t>(b) * kBrickVoxels + voxelSlot(lx, ly, lz)];
  if (occupied(v) && !occupied(color)) --occupied_;
  if (!occupied(v) && occupied(color)) ++occupied_;
  v = occupied(color) ? color : kEmpty;
  const int slot = voxelSlot(lx, ly, lz);
  std::uint64_t& word = masks_[static_cast<std::size_t>(b) * kMaskWords + (slot >> 6)];
  const std::uint64_t bit = std::uint64_t{1} << (slot & 63);
  word = occupied(color) ? (word | bit) : (word & ~bit);
  return true;
}

bool VoxelGrid::anyInColumn(int i, int j, int k0, int k1) const {
  return topInColumn(i, j, k0, k1) >= k0;
}

int VoxelGrid::topInColumn(int i, int j, int k0, int k1) const {
  if (i < min_.x() || j < min_.y() || i >= min_.x() + size_.x() || j >= min_.y() + size_.y())
    return k0 - 1;
  k0 = std::max(k0, min_.z());
  k1 = std::min(k1, min_.z() + size_.z() - 1);
  const int lx = i - min_.x(), ly = j - min_.y();
  for (int k = k1; k >= k0;) {
    const int lz = k - min_.z();
    const std::int32_t b = table_[brickSlot(lx, ly, lz)];
    if (b < 0) {
      k = min_.z() + (lz & ~(kBrick - 1)) - 1;  // skip to the top of the brick below
      continue;
    }
    if (occupied(data_[static_cast<std::size_t>(b) * kBrickVoxels + voxelSlot(lx, ly, lz)]))
      return k;
    --k;
  }
  return k0 - 1;
}

}  // namespace gnm::sim
