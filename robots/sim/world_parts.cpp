#include "robots/sim/world_parts.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace gnm::sim::world_parts {

int findFace(const WorldBuilder& b, double x, double y, int axis, int sign, double z) {
  int i = b.at(x), j = b.at(y);
  const int k = b.at(z);
  for (int n = 0; n < 4000; ++n) {
    if (i < 0 || j < 0 || i >= b.nx() || j >= b.ny()) return -1;
    if (b.occupiedAt(i, j, k)) return axis == 0 ? i : j;
    (axis == 0 ? i : j) += sign;
  }
  return -1;
}

bool paintOnWall(WorldBuilder& b, double x, double y, int axis, int sign, double u0, double u1,
                 double z0, double z1, const Picture& pic, bool whole) {
  const int f = findFace(b, x, y, axis, sign, 0.5 * (z0 + z1));
  if (f < 0) return false;
  const int a0 = b.first(u0), a1 = b.first(u1), k0 = b.first(z0), k1 = b.first(z1);
  if (a1 <= a0 || k1 <= k0) return false;
  auto at = [&](int a, int k, int off) {
    return axis == 0 ? b.occupiedAt(f + off, a, k) : b.occupiedAt(a, f + off, k);
  };
  int good = 0;
  for (int k = k0; k < k1; ++k)
    for (int a = a0; a < a1; ++a)
      if (at(a, k, 0) && !at(a, k, -sign)) ++good;
  if (whole && good < 0.97 * (a1 - a0) * (k1 - k0)) return false;
  for (int k = k0; k < k1; ++k)
    for (int a = a0; a < a1; ++a) {
      if (!at(a, k, 0) || at(a, k, -sign)) continue;
      const std::uint32_t c = pic(sign > 0 ? a - a0 : a1 - 1 - a, k - k0);
      for (int d = 0; d < 2; ++d) {
        if (d == 1 && !at(a, k, sign)) break;
        if (axis == 0)
          b.set(f + d * sign, a, k, c);
        else
          b.set(a, f + d * sign, k, c);
      }
    }
  return true;
}

Picture doorPicture(std::uint32_t leaf, std::uint32_t frame, int w, int h, double res) {
  const int handle_v = vox(1.0, res);
  return [=](int u, int v) {
    if (u < 1 || u >= w - 1 || v >= h - 1) return frame;
    if (std::abs(v - handle_v) <= 0 && u >= w - 4 && u <= w - 3) return rgb(200, 200, 190);
    if (v == h / 2 || u == w / 2) return shade(leaf, 0.85);  // panels
    return leaf;
  };
}

Picture windowPicture(std::uint32_t glass, std::uint32_t frame) {
  return [=](int u, int v) {
    if (u == 0 || v == 0) return frame;
    return v > 6 ? shade(glass, 1.15) : glass;  // a brighter reflection above
  };
}

void desk(WorldBuilder& b, const Rect& r, double h, std::uint32_t top, std::uint32_t legs,
          Rng& rng) {
  const double t = 0.05;
  b.box({r.x0, r.y0, h - t, r.x1, r.y1, h}, paint::noise(top, 0.03, 2, 11));
  for (double x : {r.x0, r.x1 - t})
    for (double y : {r.y0, r.y1 - t}) b.box({x, y, 0, x + t, y + t, h - t}, paint::solid(legs));
  if (rng.chance(0.6)) {  // a monitor
    const double mx = r.cx() + rng.uniform(-0.2, 0.2), my = r.cy();
    b.box({mx - 0.25, my - 0.05, h, mx + 0.25, my + 0.05, h + 0.35}, paint::solid(rgb(25, 25, 30)));
  }
}

void cabinet(WorldBuilder& b, const Rect& r, double h, std::uint32_t c) {
  b.hollowBox(
      {r.x0, r.y0, 0, r.x1, r.y1, h}, 0.1,
      paint::byHeight(b.first(0.1), paint::solid(shade(c, 0.6)), paint::noise(c, 0.04, 2, 3)));
}

void bookshelf(WorldBuilder& b, const Rect& r, double h, Rng& rng) {
  const std::uint32_t frame = pick(rng, kWood);
  b.hollowBox({r.x0, r.y0, 0, r.x1, r.y1, h}, 0.1, paint::solid(frame));
  const std::uint64_t seed = rng.next();
  const int shelf = b.first(0.4);
  b.recolor({r.x0, r.y0, 0.1, r.x1, r.y1, h - 0.1}, [=](int i, int j, int k) {
    if (k % shelf == 0) return frame;
    const int n = static_cast<int>(hashUnit(i + j, k / shelf, 5, seed) * 8);
    return kBookColors[n % 8];
  });
}

void plant(WorldBuilder& b, double x, double y, Rng& rng) {
  const double pot_h = rng.uniform(0.3, 0.5), r = rng.uniform(0.15, 0.25);
  b.cylinder(x, y, r, 0, pot_h, paint::solid(pick(rng, kAccentPaints)));
  const double fr = rng.uniform(0.3, 0.5);
  b.ellipsoid({x, y, pot_h + fr * 0.9}, {fr, fr, fr * 1.2}, 0.1,
              paint::speckle(rgb(50, 120, 50), rgb(90, 160, 60), 0.3, 0.15, 1, rng.next()));
}

void sofa(WorldBuilder& b, const Rect& r, bool back_low_y, bool along_x, std::uint32_t c) {
  b.box({r.x0, r.y0, 0.05, r.x1, r.y1, 0.45}, paint::noise(c, 0.05, 2, 7));
  const double t = 0.2;
  Box back = along_x ? (back_low_y ? Box{r.x0, r.y0, 0.45, r.x1, r.y0 + t, 0.85}
                                   : Box{r.x0, r.y1 - t, 0.45, r.x1, r.y1, 0.85})
                     : (back_low_y ? Box{r.x0, r.y0, 0.45, r.x0 + t, r.y1, 0.85}
                                   : Box{r.x1 - t, r.y0, 0.45, r.x1, r.y1, 0.85});
  b.box(back, paint::solid(shade(c, 0.85)));
}

void pillar(WorldBuilder& b, double x, double y, double half, double h, bool round,
            const Paint& p) {
  if (round)
    b.cylinder(x, y, half, 0, h, p);
  else
    b.box({x - half, y - half, 0, x + half, y + half, h}, p);
}

Paint pillarPaint(Rng& rng, double res) {
  const std::uint32_t a = pick(rng, kAccentPaints), c = pick(rng, kWallPaints);
  switch (rng.range(0, 2)) {
    case 0:
      return paint::stripes(a, c, 2, vox(0.2, res), vox(0.4, res));
    case 1:
      return paint::byHeight(vox(1.0, res), paint::solid(a), paint::noise(c, 0.05, 2, 3));
    default:
      return paint::noise(a, 0.08, 2, rng.next());
  }
}

Paint wallPaint(Rng& rng, double res, std::uint64_t seed) {
  const std::uint32_t base = pick(rng, kWallPaints), accent = pick(rng, kAccentPaints);
  const int dado =
      static_cast<int>(std::round(rng.uniform(0.8, 1.1) / 0.1)) * static_cast<int>(0.1 / res + 0.5);
  switch (rng.range(0, 5)) {
    case 0:
      return paint::noise(base, 0.04, 2, seed);
    case 1:  // wainscot: a darker lower part and a rail
      return paint::byHeight(dado, paint::noise(shade(accent, 1.2), 0.04, 2, seed),
                             paint::byHeight(dado + 2, paint::solid(shade(accent, 0.7)),
                                             paint::noise(base, 0.03, 2, seed)));
    case 2:  // wallpaper stripes
      return paint::stripes(base, shade(base, 0.85), rng.chance(0.5) ? 0 : 1, 2, 2);
    case 3:  // tiles (kitchen, washroom)
      return paint::byHeight(2 * dado, paint::tiles(base, shade(base, 0.7), 2, 0, 4, 1, 0.04, seed),
                             paint::noise(base, 0.03, 2, seed));
    case 4:  // brick feature wall
      return paint::bricks(rgb(160, 80, 60), rgb(200, 190, 180), 0, seed);
    default:
      return paint::byHeight(dado, paint::solid(accent), paint::noise(base, 0.04, 2, seed));
  }
}

Paint floorPaint(Rng& rng, double res, std::uint64_t seed) {
  const std::uint32_t c = pick(rng, kFloorColors);
  switch (rng.range(0, 3)) {
    case 0:  // carpet
      return paint::speckle(c, shade(c, 1.25), 0.25, 0.06, 4, seed);
    case 1:  // tiles
      return paint::tiles(shade(c, 1.3), shade(c, 0.8), 0, 1, vox(0.6, res), 1, 0.05, seed);
    case 2:  // wood planks
      return paint::planks(pick(rng, kWood), rng.chance(0.5) ? 0 : 1, 4, 24, 0.12, seed);
    default:  // checker lino
      return paint::checker(shade(c, 1.4), shade(c, 0.9), 0, 1, vox(0.4, res));
  }
}

void ceilingWithLights(WorldBuilder& b, const Rect& area, double z, double spacing, Rng& rng,
                       double res) {
  b.box({area.x0, area.y0, z, area.x1, area.y1, z + 0.1},
        paint::tiles(kCeiling, rgb(200, 198, 190), 0, 1, vox(0.6, res), 2, 0.02, 9));
  (void)rng;
  const double lw = 0.6, ll = 1.2;
  for (double y = area.y0 + spacing / 2; y + lw / 2 < area.y1; y += spacing)
    for (double x = area.x0 + spacing / 2; x + ll / 2 < area.x1; x += spacing)
      b.box({snap(x - ll / 2, 0.1), snap(y - lw / 2, 0.1), z, snap(x + ll / 2, 0.1),
             snap(y + lw / 2, 0.1), z + 0.1},
            paint::solid(kLight));
}

void tree(WorldBuilder& b, double x, double y, Rng& rng, bool conifer_ok) {
  const double trunk_r = snap(rng.uniform(0.1, 0.25), 0.05);
  const std::uint32_t bark = rng.chance(0.5) ? rgb(90, 65, 45) : rgb(110, 95, 80);
  const bool conifer = conifer_ok && rng.chance(0.4);
  const std::uint32_t leaf =
      conifer ? rgb(40, 90, 50) : (rng.chance(0.5) ? rgb(60, 130, 50) : rgb(90, 140, 50));
  const Paint leaves = paint::speckle(leaf, shade(leaf, 1.35), 0.3, 0.12, 2, rng.next());
  if (conifer) {
    const double h = rng.uniform(4.0, 7.0), r = rng.uniform(1.0, 1.8);
    b.cylinder(x, y, trunk_r, 0, 1.2, paint::stripes(bark, shade(bark, 0.8), 0, 1, 1));
    const double z0 = rng.uniform(0.9, 1.4);
    b.cone(x, y, r, z0, h, 0.12, leaves);
    b.cone(x, y, r * 0.75, z0 + (h - z0) * 0.35, h, 0.12, leaves);
  } else {
    const double trunk_h = rng.uniform(1.8, 3.0), cr = rng.uniform(1.0, 2.2);
    b.cylinder(x, y, trunk_r, 0, trunk_h + cr * 0.5,
               paint::stripes(bark, shade(bark, 0.8), 0, 1, 1));
    b.ellipsoid({x, y, trunk_h + cr * 0.8},
                {cr, cr * rng.uniform(0.8, 1.2), cr * rng.uniform(0.7, 1.0)}, 0.12, leaves);
  }
}

void bush(WorldBuilder& b, double x, double y, Rng& rng) {
  const double r = rng.uniform(0.35, 0.9);
  const std::uint32_t c = rng.chance(0.5) ? rgb(50, 110, 45) : rgb(80, 120, 40);
  b.ellipsoid({x, y, r * 0.5}, {r, r * rng.uniform(0.7, 1.3), r * 0.8}, 0.12,
              paint::speckle(c, shade(c, 1.4), 0.25, 0.12, 1, rng.next()));
}

void rock(WorldBuilder& b, double x, double y, Rng& rng) {
  const double r = rng.uniform(0.2, 0.6);
  b.ellipsoid({x, y, r * 0.3}, {r, r * rng.uniform(0.6, 1.2), r * 0.7}, 0.12,
              paint::speckle(rgb(128, 126, 120), rgb(100, 98, 95), 0.3, 0.1, 1, rng.next()));
}

void signPost(WorldBuilder& b, double x, double y, bool along_x, Rng& rng, double res) {
  const std::uint32_t post = rgb(70, 70, 75);
  b.box({x - 0.05, y - 0.05, 0, x + 0.05, y + 0.05, 2.0}, paint::solid(post));
  const Picture pic = makePoster(rng, vox(0.8, res), vox(0.5, res));
  const Box panel = along_x ? Box{x - 0.4, y - 0.05, 1.5, x + 0.4, y + 0.05, 2.0}
                            : Box{x - 0.05, y - 0.4, 1.5, x + 0.05, y + 0.4, 2.0};
  b.box(panel, [&, pic, panel, along_x](int i, int j, int k) {
    return pic(along_x ? i - b.first(panel.x0) : j - b.first(panel.y0), k - b.first(1.5));
  });
}

void lamp(WorldBuilder& b, double x, double y) {
  b.cylinder(x, y, 0.06, 0, 3.8, paint::solid(rgb(50, 55, 60)));
  b.box({x - 0.15, y - 0.15, 3.8, x + 0.15, y + 0.15, 4.0}, paint::solid(rgb(240, 236, 200)));
}

void bench(WorldBuilder& b, double x, double y, bool along_x, Rng& rng) {
  const std::uint32_t wood = pick(rng, kWood);
  const Rect r = along_x ? Rect{x - 0.8, y - 0.25, x + 0.8, y + 0.25}
                         : Rect{x - 0.25, y - 0.8, x + 0.25, y + 0.8};
  b.box({r.x0, r.y0, 0.4, r.x1, r.y1, 0.5},
        paint::planks(wood, along_x ? 0 : 1, 2, 32, 0.1, rng.next()));
  for (double t : {0.1, 0.9}) {
    const double lx = along_x ? r.x0 + t * r.w() : r.cx(), ly = along_x ? r.cy() : r.y0 + t * r.h();
    b.box({lx - 0.05, ly - 0.2, 0, lx + 0.05, ly + 0.2, 0.4}, paint::solid(rgb(40, 40, 45)));
  }
}

double segDist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = c - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace gnm::sim::world_parts
