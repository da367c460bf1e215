#include "robots/sim/world_builder.h"

#include <algorithm>
#include <cmath>

#include "robots/sim/color.h"

namespace gnm::sim {
namespace {

constexpr double kEdgeEps = 1e-6;

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
int floorMod(int a, int b) { return a - floorDiv(a, b) * b; }
int coord(int i, int j, int k, int axis) { return axis == 0 ? i : axis == 1 ? j : k; }

}  // namespace

namespace paint {

Paint solid(std::uint32_t c) {
  return [c](int, int, int) { return c; };
}

Paint noise(std::uint32_t c, double amount, int cell, std::uint64_t seed) {
  return [=](int i, int j, int k) {
    const double h = hashUnit(floorDiv(i, cell), floorDiv(j, cell), floorDiv(k, cell), seed);
    return shade(c, 1.0 + amount * (2.0 * h - 1.0));
  };
}

Paint speckle(std::uint32_t a, std::uint32_t b, double p, double amount, int cell,
              std::uint64_t seed) {
  return [=](int i, int j, int k) {
    const int ci = floorDiv(i, cell), cj = floorDiv(j, cell), ck = floorDiv(k, cell);
    const double pick = hashUnit(ci, cj, ck, seed ^ 0xabcdefULL);
    const double h = hashUnit(ci, cj, ck, seed);
    return shade(pick < p ? b : a, 1.0 + amount * (2.0 * h - 1.0));
  };
}

Paint stripes(std::uint32_t a, std::uint32_t b, int axis, int width_a, int width_b) {
  const int period = std::max(1, width_a + width_b);
  return
      [=](int i, int j, int k) { return floorMod(coord(i, j, k, axis), period) < width_a ? a : b; };
}

Paint tiles(std::uint32_t tile, std::uint32_t grout_color, int u_axis, int v_axis, int period,
            int grout, double amount, std::uint64_t seed) {
  period = std::max(2, period);
  return [=](int i, int j, int k) {
    const int u = coord(i, j, k, u_axis), v = coord(i, j, k, v_axis);
    if (floorMod(u, period) < grout || floorMod(v, period) < grout) return grout_color;
    const double h = hashUnit(floorDiv(u, period), floorDiv(v, period), u_axis * 3 + v_axis, seed);
    return shade(tile, 1.0 + amount * (2.0 * h - 1.0));
  };
}

Paint checker(std::uint32_t a, std::uint32_t b, int u_axis, int v_axis, int period) {
  period = std::max(1, period);
  return [=](int i, int j, int k) {
    const int u = floorDiv(coord(i, j, k, u_axis), period);
    const int v = floorDiv(coord(i, j, k, v_axis), period);
    return ((u + v) & 1) ? b : a;
  };
}

Paint planks(std::uint32_t c, int axis, int width, int length, double amount, std::uint64_t seed) {
  width = std::max(1, width);
  length = std::max(2, length);
  const int across = axis == 0 ? 1 : 0;
  return [=](int i, int j, int k) {
    const int row = floorDiv(coord(i, j, k, across), width);
    const int along = coord(i, j, k, axis) + row * (length / 3);  // staggered joints
    const int piece = floorDiv(along, length);
    if (floorMod(along, length) == 0) return shade(c, 0.7);
    const double h = hashUnit(row, piece, axis, seed);
    return shade(c, 1.0 + amount * (2.0 * h - 1.0));
  };
}

Paint bricks(std::uint32_t brick, std::uint32_t mortar, int u_axis, std::uint64_t seed) {
  constexpr int kCourse = 2, kLength = 6;  // voxels: 10 cm courses of 30 cm bricks at 5 cm
  return [=](int i, int j, int k) {
    const int row = floorDiv(k, kCourse);
    const int u = coord(i, j, k, u_axis) + (row & 1) * (kLength / 2);
    if (floorMod(k, kCourse) == 0 && (row % 3 == 0)) return mortar;
    if (floorMod(u, kLength) == 0) return mortar;
    const double h = hashUnit(floorDiv(u, kLength), row, u_axis, seed);
    return shade(brick, 0.85 + 0.3 * h);
  };
}

Paint byHeight(int k_split, Paint low, Paint high) {
  return [=](int i, int j, int k) { return k < k_split ? low(i, j, k) : high(i, j, k); };
}

}  // namespace paint

WorldBuilder::WorldBuilder(double width, double depth, double height, double resolution)
    : width_(width), depth_(depth), height_(height), res_(resolution) {
  const Eigen::Vector3i size(static_cast<int>(std::ceil(width / resolution - kEdgeEps)),
                             static_cast<int>(std::ceil(depth / resolution - kEdgeEps)),
                             static_cast<int>(std::ceil(height / resolution - kEdgeEps)));
  grid_ = VoxelGrid(resolution, Eigen::Vector3i::Zero(), size);
  ground_.assign(static_cast<std::size_t>(size.x()) * size.y(), kEmpty);
}

int WorldBuilder::first(double a) const {
  return static_cast<int>(std::ceil(a / res_ - 0.5 - kEdgeEps));
}

int WorldBuilder::at(double a) const { return static_cast<int>(std::floor(a / res_)); }

template <typename F>
void WorldBuilder::forBox(const Box& b, F&& f) {
  const int i0 = std::max(0, first(b.x0)), i1 = std::min(nx(), first(b.x1));
  const int j0 = std::max(0, first(b.y0)), j1 = std::min(ny(), first(b.y1));
  const int k0 = std::max(0, first(b.z0)), k1 = std::min(nz(), first(b.z1));
  for (int k = k0; k < k1; ++k)
    for (int j = j0; j < j1; ++j)
      for (int i = i0; i < i1; ++i) f(i, j, k);
}

void WorldBuilder::box(const Box& b, const Paint& p) {
  forBox(b, [&](int i, int j, int k) { grid_.set(i, j, k, p(i, j, k)); });
}

void WorldBuilder::hollowBox(const Box& b, double t, const Paint& p) {
  forBox(b, [&](int i, int j, int k) {
    const double x = (i + 0.5) * res_, y = (j + 0.5) * res_, z = (k + 0.5) * res_;
    const double d = std::min({x - b.x0, b.x1 - x, y - b.y0, b.y1 - y, z - b.z0, b.z1 - z});
    if (d < t) grid_.set(i, j, k, p(i, j, k));
  });
}

void WorldBuilder::clear(const Box& b) {
  forBox(b, [&](int i, int j, int k) { grid_.set(i, j, k, kEmpty); });
}

void WorldBuilder::cylinder(double cx, double cy, double r, double z0, double z1, const Paint& p,
                            double shell) {
  forBox({cx - r, cy - r, z0, cx + r, cy + r, z1}, [&](int i, int j, int k) {
    const double d = std::hypot((i + 0.5) * res_ - cx, (j + 0.5) * res_ - cy);
    if (d < r && (shell <= 0 || d >= r - shell)) grid_.set(i, j, k, p(i, j, k));
  });
}

void WorldBuilder::lyingCylinder(int axis, double a0, double a1, double c_other, double cz,
                                 double r, const Paint& p) {
  const Box b = axis == 0 ? Box{a0, c_other - r, cz - r, a1, c_other + r, cz + r}
                          : Box{c_other - r, a0, cz - r, c_other + r, a1, cz + r};
  forBox(b, [&](int i, int j, int k) {
    const double o = axis == 0 ? (j + 0.5) * res_ : (i + 0.5) * res_;
    if (std::hypot(o - c_other, (k + 0.5) * res_ - cz) < r) grid_.set(i, j, k, p(i, j, k));
  });
}

void WorldBuilder::ellipsoid(const Eigen::Vector3d& c, const Eigen::Vector3d& rad, double t,
                             const Paint& p) {
  forBox({c.x() - rad.x(), c.y() - rad.y(), c.z() - rad.z(), c.x() + rad.x(), c.y() + rad.y(),
          c.z() + rad.z()},
         [&](int i, int j, int k) {
           const Eigen::Vector3d q((i + 0.5) * res_ - c.x(), (j + 0.5) * res_ - c.y(),
                                   (k + 0.5) * res_ - c.z());
           const double n = q.cwiseQuotient(rad).norm();  // 1 on the surface
           if (n >= 1.0) return;
           // Distance inward from the surface, approximately, along the smallest semi-axis.
           if (t > 0 && (1.0 - n) * rad.minCoeff() >= t) return;
           grid_.set(i, j, k, p(i, j, k));
         });
}

void WorldBuilder::cone(double cx, double cy, double r, double z0, double z1, double t,
                        const Paint& p) {
  forBox({cx - r, cy - r, z0, cx + r, cy + r, z1}, [&](int i, int j, int k) {
    const double z = (k + 0.5) * res_;
    const double rz = r * (z1 - z) / (z1 - z0);
    const double d = std::hypot((i + 0.5) * res_ - cx, (j + 0.5) * res_ - cy);
    if (d < rz && d >= rz - t) grid_.set(i, j, k, p(i, j, k));
  });
}

void WorldBuilder::setGround(int i, int j, std::uint32_t c) {
  if (i < 0 || j < 0 || i >= nx() || j >= ny()) return;
  ground_[static_cast<std::size_t>(j) * nx() + i] = c;
}

std::uint32_t WorldBuilder::groundAt(int i, int j) const {
  if (i < 0 || j < 0 || i >= nx() || j >= ny()) return kEmpty;
  return ground_[static_cast<std::size_t>(j) * nx() + i];
}

void WorldBuilder::ground(const Rect& r, const Paint& p) {
  const int i0 = std::max(0, first(r.x0)), i1 = std::min(nx(), first(r.x1));
  const int j0 = std::max(0, first(r.y0)), j1 = std::min(ny(), first(r.y1));
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) setGround(i, j, p(i, j, -1));
}

void WorldBuilder::groundDisc(double cx, double cy, double r, const Paint& p) {
  const int i0 = std::max(0, first(cx - r)), i1 = std::min(nx(), first(cx + r));
  const int j0 = std::max(0, first(cy - r)), j1 = std::min(ny(), first(cy + r));
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i)
      if (std::hypot((i + 0.5) * res_ - cx, (j + 0.5) * res_ - cy) < r)
        setGround(i, j, p(i, j, -1));
}

void WorldBuilder::recolor(const Box& b, const Paint& p) {
  forBox(b, [&](int i, int j, int k) {
    if (occupied(grid_.get(i, j, k))) grid_.set(i, j, k, p(i, j, k));
  });
}

void WorldBuilder::recolorFacesToward(const Rect& in, double z0, double z1, const Paint& p) {
  // Two voxels deep, so that each face of a 4-voxel wall is an aligned pair of layers: blocks of
  // 2x2x2 voxels then share a colour and prune into single octree nodes.
  const double g = 3 * res_;
  const int i_lo = first(in.x0), i_hi = first(in.x1), j_lo = first(in.y0), j_hi = first(in.y1);
  auto inside = [&](int i, int j) { return i >= i_lo && i < i_hi && j >= j_lo && j < j_hi; };
  forBox({in.x0 - g, in.y0 - g, z0, in.x1 + g, in.y1 + g, z1}, [&](int i, int j, int k) {
    if (!occupied(grid_.get(i, j, k))) return;
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int n = 0; n < 4; ++n) {
      const int a = i + di[n], b = j + dj[n];
      const bool face = inside(a, b) && !occupied(grid_.get(a, b, k));
      const bool behind_face = occupied(grid_.get(a, b, k)) && inside(a + di[n], b + dj[n]) &&
                               !occupied(grid_.get(a + di[n], b + dj[n], k));
      if (face || behind_face) {
        grid_.set(i, j, k, p(i, j, k));
        return;
      }
    }
  });
}

World WorldBuilder::finish(const std::string& name) {
  return World(std::move(grid_), std::move(ground_), name);
}

std::function<std::uint32_t(int, int)> makePoster(Rng& rng, int w, int h) {
  static const std::uint32_t kPalette[] = {rgb(200, 40, 40),  rgb(240, 180, 30),  rgb(40, 110, 200),
                                           rgb(30, 150, 80),  rgb(240, 240, 230), rgb(30, 30, 40),
                                           rgb(230, 110, 30), rgb(130, 60, 160),  rgb(60, 190, 200),
                                           rgb(220, 90, 150), rgb(150, 200, 60),  rgb(90, 70, 50)};
  constexpr int kColors = sizeof(kPalette) / sizeof(kPalette[0]);
  const std::uint32_t background = kPalette[rng.range(0, kColors - 1)];
  const std::uint32_t frame = rng.chance(0.5) ? rgb(35, 35, 35) : rgb(235, 235, 225);
  struct Shape {
    int kind;  // 0 rect, 1 disc, 2 band, 3 text lines
    double a, b, c, d;
    std::uint32_t color;
  };
  std::vector<Shape> shapes;
  const int n = rng.range(2, 4);
  for (int s = 0; s < n; ++s) {
    std::uint32_t c;
    do c = kPalette[rng.range(0, kColors - 1)];
    while (c == background);
    shapes.push_back({rng.range(0, 3), rng.uniform(), rng.uniform(), rng.uniform(0.2, 0.6),
                      rng.uniform(0.15, 0.5), c});
  }
  return [=](int u, int v) {
    if (u <= 0 || v <= 0 || u >= w - 1 || v >= h - 1) return frame;
    const double x = (u + 0.5) / w, y = (v + 0.5) / h;
    std::uint32_t col = background;
    for (const Shape& s : shapes) {
      switch (s.kind) {
        case 0:
          if (std::abs(x - s.a) < s.c / 2 && std::abs(y - s.b) < s.d / 2) col = s.color;
          break;
        case 1:
          if (std::hypot(x - s.a, (y - s.b) * h / std::max(1, w)) < s.c / 2) col = s.color;
          break;
        case 2:
          if (std::abs(y - s.b) < s.d / 4) col = s.color;
          break;
        default:
          // Lines of "text": short dark bars in rows.
          if (y > s.b * 0.5 && y < s.b * 0.5 + s.d && (v % 3 == 0) && x > 0.12 && x < 0.88 &&
              hashUnit(u / 3, v, 1, static_cast<std::uint64_t>(s.a * 1e6)) < 0.8)
            col = s.color;
      }
    }
    return col;
  };
}

}  // namespace gnm::sim
