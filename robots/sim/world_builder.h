#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "robots/sim/rng.h"
#include "robots/sim/world.h"

namespace gnm::sim {

// A colour for a voxel by its global index (k = -1 for the ground).
using Paint = std::function<std::uint32_t(int i, int j, int k)>;

// An axis-aligned box in metres, [x0, x1) x [y0, y1) x [z0, z1).
struct Box {
  double x0, y0, z0, x1, y1, z1;
};

// An axis-aligned rectangle in the ground plane, metres.
struct Rect {
  double x0, y0, x1, y1;
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
  bool contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  bool overlaps(const Rect& o, double margin = 0) const {
    return x0 - margin < o.x1 && o.x0 < x1 + margin && y0 - margin < o.y1 && o.y0 < y1 + margin;
  }
  Rect grown(double d) const { return {x0 - d, y0 - d, x1 + d, y1 + d}; }
};

// Texture paints. Colour cells are `cell` voxels on a side so that a surface of one cell
// colour prunes into one octree node per cell (keeps .ot files small).
namespace paint {
Paint solid(std::uint32_t c);
// Brightness noise per cell: c * (1 +- amount).
Paint noise(std::uint32_t c, double amount, int cell, std::uint64_t seed);
// Two-colour noise: each cell picks a or b (probability p of b), with brightness noise.
Paint speckle(std::uint32_t a, std::uint32_t b, double p, double amount, int cell,
              std::uint64_t seed);
// Bands along an axis (0 x, 1 y, 2 z): `a` for `width_a` voxels then `b` for `width_b`.
Paint stripes(std::uint32_t a, std::uint32_t b, int axis, int width_a, int width_b);
// Tiles on the plane of axes (u, v): each tile `period` voxels with its own slight shade of
// `tile`, separated by `grout` voxels of `grout_color`.
Paint tiles(std::uint32_t tile, std::uint32_t grout_color, int u_axis, int v_axis, int period,
            int grout, double amount, std::uint64_t seed);
// Checkerboard on axes (u, v).
Paint checker(std::uint32_t a, std::uint32_t b, int u_axis, int v_axis, int period);
// Planks along `axis` (wood floors, decking): rows `width` voxels wide, each its own shade, with
// staggered joints every `length` voxels.
Paint planks(std::uint32_t c, int axis, int width, int length, double amount, std::uint64_t seed);
// Bricks on a wall (u along the wall, z up).
Paint bricks(std::uint32_t brick, std::uint32_t mortar, int u_axis, std::uint64_t seed);
// Below voxel height k_split use `low`, else `high` (wainscots, bases).
Paint byHeight(int k_split, Paint low, Paint high);
}  // namespace paint

// Writes voxels into a world under construction. Solids are filled by voxel centre: a voxel is
// set when its centre lies inside the shape (see GNM_FACTS: surfaces at centres leave no holes).
class WorldBuilder {
 public:
  // A world covering [0, width) x [0, depth) x [0, height) metres.
  WorldBuilder(double width, double depth, double height, double resolution);

  double res() const { return res_; }
  double width() const { return width_; }
  double depth() const { return depth_; }
  double height() const { return height_; }
  // First voxel index whose centre is >= a metres.
  int first(double a) const;
  // Voxel index of a coordinate.
  int at(double a) const;

  void box(const Box& b, const Paint& p);
  // Only the voxels within `t` metres of the box's surface (large closed solids).
  void hollowBox(const Box& b, double t, const Paint& p);
  void clear(const Box& b);
  // A vertical cylinder (optionally only its shell of thickness t).
  void cylinder(double cx, double cy, double r, double z0, double z1, const Paint& p,
                double shell = 0);
  // A cylinder lying along x (axis 0) or y (axis 1).
  void lyingCylinder(int axis, double a0, double a1, double c_other, double cz, double r,
                     const Paint& p);
  // The shell (thickness t) of an ellipsoid with semi-axes (rx, ry, rz), solid if t <= 0.
  void ellipsoid(const Eigen::Vector3d& c, const Eigen::Vector3d& radii, double t, const Paint& p);
  // The shell of a vertical cone from radius r at z0 to a point at z1.
  void cone(double cx, double cy, double r, double z0, double z1, double t, const Paint& p);
  // Ground colour over a rectangle (the ground below z = 0).
  void ground(const Rect& r, const Paint& p);
  // Ground colour inside a disc.
  void groundDisc(double cx, double cy, double r, const Paint& p);
  // Recolours occupied voxels inside the box.
  void recolor(const Box& b, const Paint& p);
  // Recolours the visible faces, toward `inside`, of the walls around a rectangle, two voxels
  // deep: occupied voxels next to (or one behind) a free voxel whose centre is inside the
  // rectangle, for voxel heights in [z0, z1).
  void recolorFacesToward(const Rect& inside, double z0, double z1, const Paint& p);
  bool occupiedAt(int i, int j, int k) const { return occupied(grid_.get(i, j, k)); }
  void set(int i, int j, int k, std::uint32_t c) { grid_.set(i, j, k, c); }
  std::uint32_t get(int i, int j, int k) const { return grid_.get(i, j, k); }
  void setGround(int i, int j, std::uint32_t c);
  std::uint32_t groundAt(int i, int j) const;
  int nx() const { return grid_.size().x(); }
  int ny() const { return grid_.size().y(); }
  int nz() const { return grid_.size().z(); }

  World finish(const std::string& name);

 private:
  template <typename F>
  void forBox(const Box& b, F&& f);

  double width_, depth_, height_, res_;
  VoxelGrid grid_;
  std::vector<std::uint32_t> ground_;
};

// A random poster: a framed picture of a few coloured shapes on a background, `w` x `h` voxels;
// the returned function gives the colour at (u, v) in [0, w) x [0, h).
std::function<std::uint32_t(int u, int v)> makePoster(Rng& rng, int w, int h);

}  // namespace gnm::sim
