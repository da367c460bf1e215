// Procedural worlds. Structural lengths are multiples of 0.1 m and walls start on even voxel
// indices at the default 5 cm resolution, so that surfaces of one colour cell prune to single
// octree nodes and the .ot files stay small. Every random choice comes from one seeded Rng in
// a fixed order: same options, same world.
#include "robots/sim/world_generator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/errors.h"
#include "robots/sim/color.h"
#include "robots/sim/rng.h"
#include "robots/sim/world_builder.h"

namespace gnm::sim {
namespace {

using Picture = std::function<std::uint32_t(int u, int v)>;
constexpr double kPi = std::numbers::pi;

template <std::size_t N>
std::uint32_t pick(Rng& rng, const std::uint32_t (&options)[N]) {
  return options[rng.range(0, static_cast<int>(N) - 1)];
}

double snap(double v, double step) { return std::round(v / step) * step; }
// A length in whole voxels (rounded: 0.6 / 0.05 is 11.999...).
int vox(double metres, double res) { return static_cast<int>(std::lround(metres / res)); }
// Interior walls are kWall thick, centred on a multiple of 0.1 m: at 5 cm voxels, four layers
// starting on an even index, two painted from each side (see recolorFacesToward).
constexpr double kWall = 0.2;
double wallLine(double v) { return std::round(v / 0.1) * 0.1; }

const std::uint32_t kWallPaints[] = {rgb(222, 214, 196), rgb(196, 210, 222), rgb(210, 222, 196),
                                     rgb(232, 220, 180), rgb(200, 200, 204), rgb(226, 196, 180),
                                     rgb(180, 200, 190), rgb(236, 230, 214), rgb(170, 190, 214),
                                     rgb(214, 186, 206)};
const std::uint32_t kAccentPaints[] = {rgb(150, 60, 50),   rgb(50, 90, 140), rgb(60, 120, 80),
                                       rgb(170, 120, 40),  rgb(90, 70, 120), rgb(40, 110, 120),
                                       rgb(120, 120, 130), rgb(160, 80, 110)};
const std::uint32_t kFloorColors[] = {rgb(120, 100, 80),  rgb(90, 95, 110),  rgb(140, 130, 110),
                                      rgb(100, 120, 110), rgb(150, 110, 80), rgb(110, 90, 100),
                                      rgb(130, 140, 150), rgb(80, 80, 85)};
const std::uint32_t kWood[] = {rgb(150, 105, 65), rgb(120, 80, 50), rgb(175, 135, 90),
                               rgb(95, 65, 45)};
const std::uint32_t kFurniture[] = {rgb(70, 70, 75),  rgb(180, 180, 185), rgb(140, 100, 60),
                                    rgb(60, 80, 120), rgb(200, 190, 170), rgb(120, 50, 40),
                                    rgb(50, 100, 70), rgb(90, 90, 60)};
const std::uint32_t kBookColors[] = {rgb(160, 40, 40),  rgb(40, 70, 150),   rgb(200, 170, 60),
                                     rgb(40, 120, 60),  rgb(220, 220, 210), rgb(30, 30, 30),
                                     rgb(130, 70, 140), rgb(210, 110, 40)};
const std::uint32_t kLight = rgb(250, 248, 232);
const std::uint32_t kCeiling = rgb(232, 230, 224);

// Walks from (x, y) along +-axis at height z until a solid voxel: that voxel's index on the
// axis, or -1 if none within the world.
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

// Paints a picture onto the wall face met walking from (x, y) along +-axis: u spans [u0, u1)
// along the wall, z spans [z0, z1). Only face voxels (solid, with free space toward the walker)
// are painted; when `whole` is set nothing is painted unless nearly all of the area is face
// (so pictures never straddle a door). Returns whether it painted.
bool paintOnWall(WorldBuilder& b, double x, double y, int axis, int sign, double u0, double u1,
                 double z0, double z1, const Picture& pic, bool whole = true) {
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
      // The face and the layer behind it (when solid), like recolorFacesToward.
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

// A door leaf: panel colour with a frame, a handle on one side at 1 m.
Picture doorPicture(std::uint32_t leaf, std::uint32_t frame, int w, int h, double res) {
  const int handle_v = vox(1.0, res);
  return [=](int u, int v) {
    if (u < 1 || u >= w - 1 || v >= h - 1) return frame;
    if (std::abs(v - handle_v) <= 0 && u >= w - 4 && u <= w - 3) return rgb(200, 200, 190);
    if (v == h / 2 || u == w / 2) return shade(leaf, 0.85);  // panels
    return leaf;
  };
}

// Windows in a facade: rows of framed glass panes.
Picture windowPicture(std::uint32_t glass, std::uint32_t frame) {
  return [=](int u, int v) {
    if (u == 0 || v == 0) return frame;
    return v > 6 ? shade(glass, 1.15) : glass;  // a brighter reflection above
  };
}

// ---------------------------------------------------------------------------------------------
// Furniture and fixtures.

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
  // Rows of books: colour per 5 cm slice along the shelf, shelves every 0.4 m.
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

// A wall's interior finish, chosen per room.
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

// ---------------------------------------------------------------------------------------------
// Office: binary space partition into rooms; every split wall gets a door, so all rooms connect.

struct Wall {
  int axis;            // 0: the wall is the line x = pos; 1: y = pos
  double pos, a0, a1;  // span along the other axis
};
struct Door {
  int axis;
  double pos, c, w;
};

World office(const GeneratorOptions& o, Rng& rng) {
  const double W = o.width, H = o.depth, res = o.resolution;
  const double ceil_z = 2.6, door_h = 2.1, ext = 0.2, min_room = 3.0;
  WorldBuilder b(W, H, ceil_z + 0.1, res);
  std::vector<Rect> rooms;
  std::vector<Wall> walls;
  std::vector<Door> doors;

  auto blocksDoor = [&](int wall_axis, double pos, double lo_edge, double hi_edge) {
    // A new wall at `pos` ending on the walls at lo_edge / hi_edge (other axis) must not land
    // in one of their doors.
    for (const Door& d : doors)
      if (d.axis != wall_axis &&
          (std::abs(d.pos - lo_edge) < 1e-6 || std::abs(d.pos - hi_edge) < 1e-6) &&
          std::abs(d.c - pos) < d.w / 2 + 0.3)
        return true;
    return false;
  };
  std::function<void(Rect, int)> split = [&](Rect r, int depth) {
    const bool can_x = r.w() >= 2 * min_room + 0.2, can_y = r.h() >= 2 * min_room + 0.2;
    const double area = r.w() * r.h();
    if ((!can_x && !can_y) || (depth > 1 && area < 45 && rng.chance(0.4)) ||
        (depth > 1 && area < 90 && rng.chance(0.12))) {
      rooms.push_back(r);
      return;
    }
    int axis = can_x && can_y ? (r.w() > r.h() * 1.2   ? 0
                                 : r.h() > r.w() * 1.2 ? 1
                                                       : rng.range(0, 1))
                              : (can_x ? 0 : 1);
    const double lo = axis == 0 ? r.x0 : r.y0, hi = axis == 0 ? r.x1 : r.y1;
    double pos = -1;
    for (int attempt = 0; attempt < 12 && pos < 0; ++attempt) {
      const double p = wallLine(rng.uniform(lo + min_room, hi - min_room));
      if (!blocksDoor(axis, p, axis == 0 ? r.y0 : r.x0, axis == 0 ? r.y1 : r.x1)) pos = p;
    }
    if (pos < 0) {
      rooms.push_back(r);
      return;
    }
    const double a0 = axis == 0 ? r.y0 : r.x0, a1 = axis == 0 ? r.y1 : r.x1;
    walls.push_back({axis, pos, a0, a1});
    const int n_doors = (a1 - a0) > 9 ? 2 : 1;
    for (int d = 0; d < n_doors; ++d) {
      const double w = snap(rng.uniform(0.9, 1.3), 0.1);
      const double s0 = a0 + (a1 - a0) * d / n_doors, s1 = a0 + (a1 - a0) * (d + 1) / n_doors;
      const double c = snap(rng.uniform(s0 + 0.45 + w / 2, s1 - 0.45 - w / 2), 0.1);
      doors.push_back({axis, pos, c, w});
    }
    Rect ra = r, rb = r;
    if (axis == 0) {
      ra.x1 = pos;
      rb.x0 = pos;
    } else {
      ra.y1 = pos;
      rb.y0 = pos;
    }
    split(ra, depth + 1);
    split(rb, depth + 1);
  };
  split({ext, ext, W - ext, H - ext}, 0);

  // Ground: a floor finish per room (under its walls too).
  b.ground({0, 0, W, H}, paint::noise(rgb(110, 110, 110), 0.05, 4, 1));
  std::vector<Paint> room_walls;
  for (const Rect& r : rooms) {
    b.ground(r, floorPaint(rng, res, rng.next()));
    room_walls.push_back(wallPaint(rng, res, rng.next()));
  }
  // Walls, exterior then interior, then door openings.
  const Paint raw = paint::solid(rgb(200, 200, 200));
  b.box({0, 0, 0, W, ext, ceil_z}, raw);
  b.box({0, H - ext, 0, W, H, ceil_z}, raw);
  b.box({0, 0, 0, ext, H, ceil_z}, raw);
  b.box({W - ext, 0, 0, W, H, ceil_z}, raw);
  for (const Wall& w : walls) {
    if (w.axis == 0)
      b.box({w.pos - kWall / 2, w.a0 - kWall / 2, 0, w.pos + kWall / 2, w.a1 + kWall / 2, ceil_z},
            raw);
    else
      b.box({w.a0 - kWall / 2, w.pos - kWall / 2, 0, w.a1 + kWall / 2, w.pos + kWall / 2, ceil_z},
            raw);
  }
  for (std::size_t n = 0; n < rooms.size(); ++n)
    b.recolorFacesToward(rooms[n], 0, ceil_z, room_walls[n]);
  for (const Door& d : doors) {
    const std::uint32_t frame = pick(rng, kWood),
                        leaf = rng.chance(0.5) ? pick(rng, kWood) : pick(rng, kAccentPaints);
    const double f0 = d.c - d.w / 2 - 0.1, f1 = d.c + d.w / 2 + 0.1;
    const double t = kWall / 2;
    if (d.axis == 0) {
      b.recolor({d.pos - t, f0, 0, d.pos + t, f1, door_h + 0.1}, paint::solid(frame));
      b.clear({d.pos - t, d.c - d.w / 2, 0, d.pos + t, d.c + d.w / 2, door_h});
    } else {
      b.recolor({f0, d.pos - t, 0, f1, d.pos + t, door_h + 0.1}, paint::solid(frame));
      b.clear({d.c - d.w / 2, d.pos - t, 0, d.c + d.w / 2, d.pos + t, door_h});
    }
    // The open leaf lies against the wall beside the opening, on one side; a sign by the door.
    const int side = rng.chance(0.5) ? 1 : -1;
    const double lx = d.axis == 0 ? d.pos - side * 0.3 : d.c + d.w / 2 + 0.15 + d.w / 2;
    const double ly = d.axis == 0 ? d.c + d.w / 2 + 0.15 + d.w / 2 : d.pos - side * 0.3;
    const int wv = vox(d.w, res), hv = vox(door_h, res);
    paintOnWall(b, lx, ly, d.axis, side, d.c + d.w / 2 + 0.15, d.c + d.w / 2 + 0.15 + d.w, 0,
                door_h, doorPicture(leaf, shade(leaf, 0.7), wv, hv, res), false);
    const double sx = d.axis == 0 ? d.pos + side * 0.3 : d.c - d.w / 2 - 0.4;
    const double sy = d.axis == 0 ? d.c - d.w / 2 - 0.4 : d.pos + side * 0.3;
    paintOnWall(b, sx, sy, d.axis, -side, d.c - d.w / 2 - 0.5, d.c - d.w / 2 - 0.25, 1.4, 1.6,
                makePoster(rng, 5, 4), false);
  }
  // Per room: posters, furniture along the walls, pillars and desk islands in large rooms.
  auto nearDoor = [&](const Rect& item) {
    for (const Door& d : doors) {
      const double dx = d.axis == 0 ? d.pos : d.c, dy = d.axis == 0 ? d.c : d.pos;
      if (item.grown(0.6 + d.w / 2).contains(dx, dy)) return true;
    }
    return false;
  };
  for (const Rect& r : rooms) {
    const Rect in{r.x0 + kWall / 2, r.y0 + kWall / 2, r.x1 - kWall / 2, r.y1 - kWall / 2};
    const int n_posters = rng.range(1, 3);
    for (int p = 0; p < n_posters; ++p) {
      const int side = rng.range(0, 3);  // 0 -x wall, 1 +x, 2 -y, 3 +y
      const int axis = side < 2 ? 0 : 1, sign = (side % 2 == 0) ? -1 : 1;
      const double pw = snap(rng.uniform(0.5, 1.2), 0.1), ph = snap(rng.uniform(0.6, 1.1), 0.1);
      const double span0 = axis == 0 ? in.y0 : in.x0, span1 = axis == 0 ? in.y1 : in.x1;
      if (span1 - span0 < pw + 0.4) continue;
      const double u = snap(rng.uniform(span0 + 0.2, span1 - 0.2 - pw), 0.1);
      const double z0 = snap(rng.uniform(1.0, 1.4), 0.1);
      paintOnWall(b, r.cx(), axis == 0 ? u + pw / 2 : r.cy(), axis, sign, u, u + pw, z0, z0 + ph,
                  makePoster(rng, vox(pw, res), vox(ph, res)));
    }
    // Furniture along each side, walking along the wall with gaps.
    for (int side = 0; side < 4; ++side) {
      const bool along_x = side >= 2;  // items line up along x on the -y / +y walls
      const double s0 = along_x ? in.x0 : in.y0, s1 = along_x ? in.x1 : in.y1;
      double s = s0 + snap(rng.uniform(0.2, 1.0), 0.1);
      while (true) {
        const int kind = rng.range(0, 6);
        const double len = snap(kind == 3 ? 0.5 : rng.uniform(0.8, 1.8), 0.1);
        const double dep = snap(kind == 1 ? 0.7 : kind == 4 ? 0.9 : rng.uniform(0.35, 0.6), 0.1);
        if (s + len > s1 - 0.2) break;
        if (std::min(r.w(), r.h()) < 2 * dep + 1.4) break;
        Rect item;
        if (side == 0) item = {in.x0, s, in.x0 + dep, s + len};
        if (side == 1) item = {in.x1 - dep, s, in.x1, s + len};
        if (side == 2) item = {s, in.y0, s + len, in.y0 + dep};
        if (side == 3) item = {s, in.y1 - dep, s + len, in.y1};
        if (!nearDoor(item) && rng.chance(0.7)) {
          const std::uint32_t c = pick(rng, kFurniture);
          switch (kind) {
            case 0:
              cabinet(b, item, snap(rng.uniform(0.8, 2.0), 0.1), c);
              break;
            case 1:
              desk(b, item, 0.75, pick(rng, kWood), rgb(60, 60, 65), rng);
              break;
            case 2:
              bookshelf(b, item, snap(rng.uniform(1.2, 2.2), 0.1), rng);
              break;
            case 3:
              plant(b, item.cx(), item.cy(), rng);
              break;
            case 4:
              sofa(b, item, side == 2, along_x, c);
              break;
            case 5:  // a copier / vending machine
              b.hollowBox(
                  {item.x0, item.y0, 0, item.x1, item.y1, snap(rng.uniform(1.0, 1.8), 0.1)}, 0.1,
                  paint::byHeight(b.first(0.9), paint::solid(c), paint::solid(shade(c, 1.3))));
              break;
            default:  // a low table with a lamp
              b.box({item.x0, item.y0, 0, item.x1, item.y1, 0.5}, paint::solid(pick(rng, kWood)));
          }
        }
        s += len + snap(rng.uniform(0.3, 1.5), 0.1);
      }
    }
    if (std::min(r.w(), r.h()) >= 6.0) {
      // A pillar or two, and an island of desks, well away from the walls.
      const int n = rng.range(1, 2);
      const Paint pp = pillarPaint(rng, res);
      const bool round = rng.chance(0.5);
      for (int p = 0; p < n; ++p)
        pillar(b, snap(r.x0 + r.w() * (p + 1) / (n + 1), 0.1),
               snap(r.cy() + rng.uniform(-0.5, 0.5), 0.1), 0.2, ceil_z, round, pp);
      if (rng.chance(0.7)) {
        const double dx = snap(std::min(3.2, r.w() - 4.0), 0.1), dy = 1.4;
        const double x0 = snap(r.cx() - dx / 2, 0.1), y0 = snap(r.cy() + 0.6, 0.1);
        if (dx >= 1.6)
          for (double x = x0; x + 1.6 <= x0 + dx + 1e-6; x += 1.6)
            desk(b, {x, y0, x + 1.5, y0 + dy / 2}, 0.75, pick(rng, kWood), rgb(60, 60, 65), rng);
      }
    }
  }
  ceilingWithLights(b, {0, 0, W, H}, ceil_z, 2.4, rng, res);
  return b.finish("office");
}

// ---------------------------------------------------------------------------------------------
// Corridors: a lattice of long corridors along a random spanning tree plus a few loops.

World corridors(const GeneratorOptions& o, Rng& rng) {
  const double W = o.width, H = o.depth, res = o.resolution;
  const double wall_h = 2.7, margin = 1.6;
  WorldBuilder b(W, H, wall_h + 0.1, res);
  const int nx = std::max(2, static_cast<int>((W - 2 * margin) / 5.5) + 1);
  const int ny = std::max(2, static_cast<int>((H - 2 * margin) / 5.5) + 1);
  std::vector<double> xs(nx), ys(ny);
  for (int i = 0; i < nx; ++i)
    xs[i] = snap(margin + (W - 2 * margin) * i / (nx - 1) +
                     (i > 0 && i < nx - 1 ? rng.uniform(-0.8, 0.8) : 0),
                 0.1);
  for (int j = 0; j < ny; ++j)
    ys[j] = snap(margin + (H - 2 * margin) * j / (ny - 1) +
                     (j > 0 && j < ny - 1 ? rng.uniform(-0.8, 0.8) : 0),
                 0.1);
  // Random depth-first spanning tree over the lattice nodes, then extra loop edges.
  struct Edge {
    int a, b;
  };
  std::vector<Edge> edges;
  std::vector<bool> seen(nx * ny, false);
  std::vector<int> stack = {rng.range(0, nx * ny - 1)};
  seen[stack[0]] = true;
  while (!stack.empty()) {
    const int n = stack.back();
    const int ci = n % nx, cj = n / nx;
    std::vector<int> next;
    if (ci > 0 && !seen[n - 1]) next.push_back(n - 1);
    if (ci < nx - 1 && !seen[n + 1]) next.push_back(n + 1);
    if (cj > 0 && !seen[n - nx]) next.push_back(n - nx);
    if (cj < ny - 1 && !seen[n + nx]) next.push_back(n + nx);
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const int m = next[rng.range(0, static_cast<int>(next.size()) - 1)];
    seen[m] = true;
    edges.push_back({n, m});
    stack.push_back(m);
  }
  for (int n = 0; n < nx * ny; ++n) {
    if (n % nx < nx - 1 && rng.chance(0.25)) edges.push_back({n, n + 1});
    if (n / nx < ny - 1 && rng.chance(0.25)) edges.push_back({n, n + nx});
  }
  // Corridor rectangles and lobbies.
  std::vector<Rect> halls;
  for (const Edge& e : edges) {
    const double cw = snap(rng.uniform(1.8, 2.6), 0.2);
    const double x0 = std::min(xs[e.a % nx], xs[e.b % nx]),
                 x1 = std::max(xs[e.a % nx], xs[e.b % nx]);
    const double y0 = std::min(ys[e.a / nx], ys[e.b / nx]),
                 y1 = std::max(ys[e.a / nx], ys[e.b / nx]);
    halls.push_back({x0 - cw / 2, y0 - cw / 2, x1 + cw / 2, y1 + cw / 2});
  }
  const std::size_t n_corridors = halls.size();
  for (int n = 0; n < nx * ny; ++n)
    if (rng.chance(0.2)) {
      const double s = snap(rng.uniform(3.0, 4.4), 0.2) / 2;
      halls.push_back({xs[n % nx] - s, ys[n / nx] - s, xs[n % nx] + s, ys[n / nx] + s});
    }
  cv::Mat free = cv::Mat::zeros(b.ny(), b.nx(), CV_8U);
  for (const Rect& h : halls) {
    const int i0 = std::max(0, b.first(h.x0)), i1 = std::min(b.nx(), b.first(h.x1));
    const int j0 = std::max(0, b.first(h.y0)), j1 = std::min(b.ny(), b.first(h.y1));
    if (i1 > i0 && j1 > j0) free(cv::Rect(i0, j0, i1 - i0, j1 - j0)).setTo(1);
  }
  // Floors and walls.
  b.ground({0, 0, W, H}, paint::noise(rgb(90, 90, 92), 0.05, 4, 2));
  std::vector<Paint> wing_walls;
  for (std::size_t h = 0; h < halls.size(); ++h) {
    const std::uint32_t c = pick(rng, kFloorColors);
    b.ground(halls[h], rng.chance(0.6) ? paint::tiles(shade(c, 1.4), shade(c, 0.9), 0, 1,
                                                      vox(0.3, res) * 2, 1, 0.05, rng.next())
                                       : paint::speckle(shade(c, 1.2), shade(c, 1.5), 0.3, 0.05, 4,
                                                        rng.next()));
    wing_walls.push_back(wallPaint(rng, res, rng.next()));
  }
  // Everything that is not corridor is solid (one colour, so it prunes to a few large octree
  // nodes); only the corridors' faces get painted.
  const std::uint32_t raw = rgb(200, 200, 200);
  for (int j = 0; j < b.ny(); ++j)
    for (int i = 0; i < b.nx(); ++i)
      if (!free.at<std::uint8_t>(j, i))
        for (int k = 0; k < b.first(wall_h); ++k) b.set(i, j, k, raw);
  for (std::size_t h = 0; h < halls.size(); ++h)
    b.recolorFacesToward(halls[h], 0, wall_h, wing_walls[h]);
  // Along each corridor: closed doors with number plates, posters, extinguishers, benches.
  for (std::size_t h = 0; h < n_corridors; ++h) {
    const Rect& r = halls[h];
    const bool along_x = r.w() > r.h();
    const double len = along_x ? r.w() : r.h();
    for (int sign : {-1, 1}) {
      double s = snap(rng.uniform(1.5, 3.0), 0.1);
      while (s < len - 1.5) {
        const double u = (along_x ? r.x0 : r.y0) + s;
        const double cx = along_x ? u : r.cx(), cy = along_x ? r.cy() : u;
        const int axis = along_x ? 1 : 0;
        const int what = rng.range(0, 9);
        if (what < 5) {
          const double dw = 1.0;
          const std::uint32_t leaf = rng.chance(0.6) ? pick(rng, kWood) : pick(rng, kAccentPaints);
          paintOnWall(b, cx, cy, axis, sign, u - dw / 2, u + dw / 2, 0, 2.1,
                      doorPicture(leaf, rgb(70, 70, 70), vox(dw, res), vox(2.1, res), res));
          paintOnWall(b, cx, cy, axis, sign, u + dw / 2 + 0.15, u + dw / 2 + 0.4, 1.4, 1.6,
                      makePoster(rng, 5, 4));
          s += snap(rng.uniform(2.5, 4.0), 0.1);
        } else if (what < 8) {
          const double pw = snap(rng.uniform(0.5, 1.0), 0.1), ph = snap(rng.uniform(0.6, 1.0), 0.1);
          paintOnWall(b, cx, cy, axis, sign, u - pw / 2, u + pw / 2, 1.1, 1.1 + ph,
                      makePoster(rng, vox(pw, res), vox(ph, res)));
          s += snap(rng.uniform(1.5, 3.0), 0.1);
        } else {
          // A red extinguisher cabinet on the wall (a shallow box standing out).
          const int f = findFace(b, cx, cy, axis, sign, 1.0);
          if (f >= 0) {
            const double face = (sign > 0 ? f : f + 1) * res;  // the wall's surface
            const double o0 = sign > 0 ? face - 0.15 : face, o1 = sign > 0 ? face : face + 0.15;
            if (along_x)
              b.box({u - 0.2, o0, 0.7, u + 0.2, o1, 1.3},
                    paint::byHeight(b.first(1.2), paint::solid(rgb(200, 30, 30)),
                                    paint::solid(rgb(240, 240, 240))));
            else
              b.box({o0, u - 0.2, 0.7, o1, u + 0.2, 1.3},
                    paint::byHeight(b.first(1.2), paint::solid(rgb(200, 30, 30)),
                                    paint::solid(rgb(240, 240, 240))));
          }
          s += snap(rng.uniform(2.0, 3.0), 0.1);
        }
      }
    }
    // A hanging sign over the middle of the corridor.
    if (rng.chance(0.6)) {
      const Picture pic = makePoster(rng, vox(0.8, res), vox(0.3, res));
      const std::uint32_t c = rng.chance(0.5) ? rgb(30, 140, 70) : pick(rng, kAccentPaints);
      const double u = along_x ? r.cx() + rng.uniform(-1, 1) : r.cy() + rng.uniform(-1, 1);
      const Box sign_box =
          along_x
              ? Box{snap(u, 0.1) - 0.05, r.cy() - 0.4, 2.2, snap(u, 0.1) + 0.05, r.cy() + 0.4, 2.5}
              : Box{r.cx() - 0.4, snap(u, 0.1) - 0.05, 2.2, r.cx() + 0.4, snap(u, 0.1) + 0.05, 2.5};
      b.box(sign_box, [&, c](int i, int j, int k) {
        const int a = along_x ? j - b.first(sign_box.y0) : i - b.first(sign_box.x0);
        const std::uint32_t p = pic(a, k - b.first(2.2));
        return (p == rgb(35, 35, 35) || p == rgb(235, 235, 225)) ? c : p;
      });
    }
  }
  // Benches and plants in the lobbies.
  for (std::size_t h = n_corridors; h < halls.size(); ++h) {
    const Rect& r = halls[h];
    const double bx = snap(r.cx() - 0.7, 0.1), by = snap(r.y0 + 0.15, 0.1);
    b.box({bx, by, 0.05, bx + 1.4, by + 0.4, 0.45},
          paint::planks(pick(rng, kWood), 0, 2, 14, 0.1, rng.next()));
    plant(b, r.x1 - 0.45, r.y1 - 0.45, rng);
  }
  // Ceiling with lights along the corridors.
  const int kc = b.first(wall_h), light_every = vox(1.0, res);
  for (int j = 0; j < b.ny(); ++j)
    for (int i = 0; i < b.nx(); ++i) {
      const bool light =
          free.at<std::uint8_t>(j, i) && (i / light_every) % 3 == 0 && (j / light_every) % 3 == 0;
      b.set(i, j, kc, light ? kLight : kCeiling);
      b.set(i, j, kc + 1, light ? kLight : kCeiling);
    }
  return b.finish("corridors");
}

// ---------------------------------------------------------------------------------------------
// Warehouse: racks in rows with aisles, a loading area with dock doors and pallets.

void rack(WorldBuilder& b, const Rect& r, double h, Rng& rng, double res) {
  const std::uint32_t upright = rng.chance(0.5) ? rgb(40, 70, 150) : rgb(60, 60, 65);
  const std::uint32_t beam = rng.chance(0.7) ? rgb(230, 110, 30) : rgb(230, 190, 40);
  const int bays = std::max(1, static_cast<int>(std::round(r.w() / 2.4)));
  const double bay = r.w() / bays;
  for (int n = 0; n <= bays; ++n) {
    const double x = std::min(r.x1 - 0.1, snap(r.x0 + n * bay, 0.1));
    for (double y : {r.y0, r.y1 - 0.1})
      b.box({x, y, 0, x + 0.1, y + 0.1, h}, paint::solid(upright));
  }
  std::vector<double> levels = {0.1};
  while (levels.back() + 1.3 < h - 0.2)
    levels.push_back(snap(levels.back() + rng.uniform(1.1, 1.5), 0.1));
  const std::uint32_t kBoxes[] = {rgb(176, 140, 96), rgb(160, 124, 84), rgb(190, 156, 110),
                                  rgb(150, 115, 80), rgb(50, 90, 170),  rgb(180, 40, 40),
                                  rgb(60, 140, 70),  rgb(210, 200, 180)};
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const double z = levels[l];
    for (double y : {r.y0, r.y1 - 0.05})
      b.box({r.x0, y, z, r.x1, y + 0.05, z + 0.1}, paint::solid(beam));
    b.box({r.x0, r.y0, z + 0.05, r.x1, r.y1, z + 0.1},
          paint::checker(rgb(120, 120, 125), rgb(90, 90, 95), 0, 1, 1));
    const double top = l + 1 < levels.size() ? levels[l + 1] : h;
    for (int n = 0; n < bays; ++n) {
      double x = r.x0 + n * bay + 0.15;
      const double x_end = r.x0 + (n + 1) * bay - 0.1;
      while (x + 0.4 < x_end) {
        const double bw = std::min(x_end - x, snap(rng.uniform(0.4, 1.2), 0.1));
        const double bh = std::min(top - z - 0.25, snap(rng.uniform(0.3, 1.0), 0.1));
        if (bh < 0.2 || rng.chance(0.15)) {
          x += bw + 0.1;
          continue;
        }
        const double inset = snap(rng.uniform(0.0, 0.2), 0.05);
        const std::uint32_t c =
            rng.chance(0.75) ? kBoxes[rng.range(0, 3)] : kBoxes[rng.range(4, 7)];
        b.hollowBox({x, r.y0 + 0.1 + inset, z + 0.1, x + bw, r.y1 - 0.1 - inset, z + 0.1 + bh}, 0.1,
                    paint::noise(c, 0.05, 2, rng.next()));
        // A white label on each long face.
        b.recolor(
            {x + bw * 0.3, r.y0, z + 0.1 + bh * 0.4, x + bw * 0.6, r.y1, z + 0.1 + bh * 0.65},
            [&, c](int i, int j, int k) {
              return (j == b.first(r.y0 + 0.1 + inset) || j == b.first(r.y1 - 0.1 - inset) - 1)
                         ? rgb(235, 235, 230)
                         : c;
            });
        x += bw + 0.1;
      }
    }
  }
  (void)res;
}

World warehouse(const GeneratorOptions& o, Rng& rng) {
  const double W = o.width, H = o.depth, res = o.resolution;
  const double wall_h = 5.0, ext = 0.2;
  WorldBuilder b(W, H, wall_h + 0.1, res);
  b.ground({0, 0, W, H},
           paint::speckle(rgb(150, 150, 145), rgb(130, 130, 128), 0.2, 0.05, 4, rng.next()));
  const Paint corrugated =
      paint::byHeight(b.first(1.2), paint::solid(rgb(110, 110, 115)), [](int i, int j, int k) {
        return ((i + j) / 2) % 2 ? rgb(170, 176, 184) : rgb(150, 156, 164);
      });
  b.box({0, 0, 0, W, ext, wall_h}, corrugated);
  b.box({0, H - ext, 0, W, H, wall_h}, corrugated);
  b.box({0, 0, 0, ext, H, wall_h}, corrugated);
  b.box({W - ext, 0, 0, W, H, wall_h}, corrugated);
  // Dock doors on the south wall, with hazard stripes on the floor in front.
  const double loading = std::min(4.0, H * 0.25);
  for (double x = 2.0; x + 3.0 < W - 1.5; x += snap(rng.uniform(4.5, 7.0), 0.1)) {
    paintOnWall(
        b, x + 1.5, 1.0, 1, -1, x, x + 3.0, 0, 3.6,
        [](int u, int v) { return v % 4 == 0 ? rgb(90, 95, 100) : rgb(150, 160, 170); }, false);
    b.ground({x, ext, x + 3.0, ext + 0.6},
             paint::stripes(rgb(230, 190, 30), rgb(30, 30, 30), 0, 4, 4));
  }
  // Racks in rows along x, aisles between; each row is split by cross aisles.
  const double margin = 1.5;
  double y = ext + loading + 0.5;
  int row = 0;
  while (true) {
    const double depth = rng.chance(0.5) ? 2.0 : 1.0;
    if (y + depth > H - ext - margin) break;
    double x = ext + margin;
    while (x + 4.0 < W - ext - margin) {
      const double len = std::min(W - ext - margin - x, snap(rng.uniform(5.0, 10.0), 0.1));
      if (len < 3.0) break;
      const Rect r{snap(x, 0.1), snap(y, 0.1), snap(x + len, 0.1), snap(y + depth, 0.1)};
      rack(b, r, snap(rng.uniform(2.6, 4.2), 0.1), rng, res);
      // Floor markings around the rack, and a hanging number panel at its west end.
      b.ground(r.grown(0.2), paint::solid(rgb(225, 190, 40)));
      b.ground(r.grown(0.1), paint::solid(rgb(150, 150, 145)));
      const Picture pic = makePoster(rng, vox(0.8, res), vox(0.6, res));
      b.box({r.x0 - 0.1, r.cy() - 0.4, 3.6, r.x0, r.cy() + 0.4, 4.2},
            [&, pic, r](int i, int j, int k) {
              return pic(j - b.first(r.cy() - 0.4), k - b.first(3.6));
            });
      x += len + snap(rng.uniform(2.4, 3.2), 0.1);
    }
    y += depth + snap(rng.uniform(2.4, 3.2), 0.1);
    ++row;
  }
  // Pilasters along the long walls with hazard-striped bases; pallets in the loading area.
  for (double x = 3.0; x < W - 2.0; x += 6.0)
    for (double yy : {ext, H - ext - 0.3}) {
      const double xx = snap(x, 0.1);
      b.box(
          {xx, yy, 0, xx + 0.3, yy + 0.3, wall_h},
          paint::byHeight(b.first(1.0), paint::stripes(rgb(230, 190, 30), rgb(30, 30, 30), 2, 2, 2),
                          paint::solid(rgb(170, 170, 165))));
    }
  for (int p = 0; p < std::max(2, static_cast<int>(W / 5)); ++p) {
    const double px = snap(rng.uniform(2.0, W - 3.5), 0.1),
                 py = snap(rng.uniform(ext + 1.0, ext + loading - 0.8), 0.1);
    const double pw = 1.2, pd = 0.8;
    b.box({px, py, 0, px + pw, py + pd, 0.15},
          paint::stripes(pick(rng, kWood), rgb(90, 70, 50), 0, 3, 1));
    if (rng.chance(0.7))
      b.hollowBox({px + 0.05, py + 0.05, 0.15, px + pw - 0.05, py + pd - 0.05,
                   snap(rng.uniform(0.6, 1.5), 0.1)},
                  0.1, paint::noise(rgb(176, 140, 96), 0.06, 2, rng.next()));
  }
  // Roof with rows of lights.
  b.box({0, 0, wall_h, W, H, wall_h + 0.1},
        paint::stripes(rgb(120, 125, 130), rgb(100, 105, 110), 0, 8, 2));
  for (double ly = 3.0; ly < H - 1; ly += 4.0)
    for (double lx = 2.0; lx < W - 2; lx += 3.0)
      b.box({snap(lx, 0.1), snap(ly, 0.1), wall_h, snap(lx, 0.1) + 1.4, snap(ly, 0.1) + 0.3,
             wall_h + 0.1},
            paint::solid(kLight));
  (void)row;
  return b.finish("warehouse");
}

// ---------------------------------------------------------------------------------------------
// Outdoor pieces.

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

// Distance from a point to a segment.
double segDist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = c - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// ---------------------------------------------------------------------------------------------
// Campus: a grid of sidewalks on grass; buildings in the blocks; trees, lamps, benches, signs.

World campus(const GeneratorOptions& o, Rng& rng) {
  const double W = o.width, H = o.depth, res = o.resolution;
  WorldBuilder b(W, H, 10.0, res);
  const double hedge = 0.6, inner = hedge + 0.8;
  b.ground({0, 0, W, H},
           paint::speckle(rgb(70, 125, 55), rgb(95, 145, 60), 0.35, 0.08, 4, rng.next()));
  // Sidewalk lines: positions along x and y, at least 7 m apart.
  auto lines = [&](double extent) {
    std::vector<double> v;
    double p = inner + rng.uniform(2.0, 5.0);
    while (p < extent - inner - 2.0) {
      v.push_back(snap(p, 0.1));
      p += rng.uniform(8.0, 13.0);
    }
    if (v.empty()) v.push_back(snap(extent / 2, 0.1));
    return v;
  };
  const std::vector<double> vx = lines(W), vy = lines(H);
  struct Walk {
    Eigen::Vector2d a, c;
    double w;
  };
  std::vector<Walk> walks;
  for (double x : vx)
    walks.push_back({{x, inner}, {x, H - inner}, snap(rng.uniform(2.0, 3.0), 0.2)});
  for (double y : vy)
    walks.push_back({{inner, y}, {W - inner, y}, snap(rng.uniform(2.0, 3.0), 0.2)});
  walks.push_back(
      {{inner + 1, inner + 1}, {W - inner - 1, H - inner - 1}, 2.0});  // a diagonal short cut
  auto onWalk = [&](double x, double y, double margin) {
    for (const Walk& w : walks)
      if (segDist({x, y}, w.a, w.c) < w.w / 2 + margin) return true;
    return false;
  };
  std::vector<Paint> walk_paint;
  for (std::size_t n = 0; n < walks.size(); ++n) {
    const int kind = rng.range(0, 2);
    walk_paint.push_back(
        kind == 0 ? paint::tiles(rgb(185, 182, 175), rgb(140, 138, 132), 0, 1, vox(1.0, res), 1,
                                 0.04, rng.next())
        : kind == 1
            ? paint::bricks(rgb(170, 90, 70), rgb(150, 140, 130), 0, rng.next())
            : paint::speckle(rgb(165, 160, 150), rgb(140, 136, 128), 0.3, 0.05, 2, rng.next()));
  }
  for (int j = 0; j < b.ny(); ++j)
    for (int i = 0; i < b.nx(); ++i) {
      const Eigen::Vector2d p((i + 0.5) * res, (j + 0.5) * res);
      for (std::size_t n = 0; n < walks.size(); ++n)
        if (segDist(p, walks[n].a, walks[n].c) < walks[n].w / 2) {
          b.setGround(i, j, walk_paint[n](i, j, -1));
          break;
        }
    }
  // A plaza with a fountain at one crossing.
  const double px = vx[rng.range(0, static_cast<int>(vx.size()) - 1)],
               py = vy[rng.range(0, static_cast<int>(vy.size()) - 1)];
  b.groundDisc(px, py, 3.6,
               paint::tiles(rgb(200, 190, 170), rgb(150, 140, 125), 0, 1, 8, 1, 0.05, rng.next()));
  b.cylinder(px, py, 1.3, 0, 0.6, paint::solid(rgb(170, 165, 160)), 0.15);
  b.cylinder(px, py, 1.15, 0, 0.45, paint::noise(rgb(60, 110, 170), 0.08, 2, rng.next()));
  b.cylinder(px, py, 0.15, 0.45, 1.6, paint::solid(rgb(170, 165, 160)));
  // Buildings in the blocks between sidewalks.
  std::vector<double> bx = {inner}, by = {inner};
  for (double x : vx) bx.push_back(x);
  for (double y : vy) by.push_back(y);
  bx.push_back(W - inner);
  by.push_back(H - inner);
  std::vector<Rect> buildings;
  const std::uint32_t kFacades[] = {rgb(170, 90, 70),   rgb(210, 200, 180), rgb(160, 160, 165),
                                    rgb(200, 170, 120), rgb(120, 130, 150), rgb(230, 225, 215)};
  for (std::size_t a = 0; a + 1 < bx.size(); ++a)
    for (std::size_t c = 0; c + 1 < by.size(); ++c) {
      const Rect block{bx[a] + 2.6, by[c] + 2.6, bx[a + 1] - 2.6, by[c + 1] - 2.6};
      if (block.w() < 4.0 || block.h() < 4.0 || !rng.chance(0.6)) continue;
      const double w = snap(std::min(block.w(), rng.uniform(4.0, 14.0)), 0.2);
      const double d = snap(std::min(block.h(), rng.uniform(4.0, 12.0)), 0.2);
      const double x0 = snap(block.x0 + rng.uniform(0, block.w() - w), 0.2),
                   y0 = snap(block.y0 + rng.uniform(0, block.h() - d), 0.2);
      const Rect r{x0, y0, x0 + w, y0 + d};
      if (r.grown(1.0).contains(px, py) || onWalk(r.cx(), r.cy(), std::max(w, d) / 2)) continue;
      const double h = snap(rng.uniform(4.0, 9.0), 0.2);
      const std::uint32_t facade = pick(rng, kFacades);
      const Paint fp = rng.chance(0.4)
                           ? paint::bricks(facade, shade(facade, 1.3), 0, rng.next())
                           : paint::byHeight(b.first(0.6), paint::solid(shade(facade, 0.6)),
                                             paint::noise(facade, 0.04, 2, rng.next()));
      b.hollowBox({r.x0, r.y0, 0, r.x1, r.y1, h}, 0.1, fp);
      buildings.push_back(r);
      // Windows on every storey of every facade; an entrance with a sign on one side.
      const std::uint32_t glass = rng.chance(0.5) ? rgb(60, 80, 110) : rgb(40, 55, 70),
                          frame = rng.chance(0.5) ? rgb(235, 235, 230) : rgb(40, 40, 40);
      const double ww = snap(rng.uniform(0.8, 1.6), 0.1), wh = snap(rng.uniform(1.0, 1.6), 0.1),
                   pitch = ww + snap(rng.uniform(0.8, 1.6), 0.1);
      const int entrance_side = rng.range(0, 3);
      for (int side = 0; side < 4; ++side) {
        const int axis = side < 2 ? 1 : 0;          // walk toward the wall along this axis
        const int sign = (side % 2 == 0) ? 1 : -1;  // from outside toward the building
        const double lo = axis == 1 ? r.x0 : r.y0, hi = axis == 1 ? r.x1 : r.y1;
        const double outside =
            axis == 1 ? (sign > 0 ? r.y0 - 0.5 : r.y1 + 0.5) : (sign > 0 ? r.x0 - 0.5 : r.x1 + 0.5);
        const double mid = 0.5 * (lo + hi);
        const double ex = axis == 1 ? mid : outside, ey = axis == 1 ? outside : mid;
        for (double z = 0.9; z + wh < h - 0.4; z += 3.0)
          for (double u = lo + 0.6; u + ww < hi - 0.5; u += pitch) {
            if (side == entrance_side && z < 1 && std::abs(u + ww / 2 - mid) < 1.6) continue;
            const double wx = axis == 1 ? u + ww / 2 : outside,
                         wy = axis == 1 ? outside : u + ww / 2;
            paintOnWall(b, wx, wy, axis, sign, u, u + ww, z, z + wh, windowPicture(glass, frame),
                        false);
          }
        if (side == entrance_side) {
          paintOnWall(
              b, ex, ey, axis, sign, mid - 0.9, mid + 0.9, 0, 2.4,
              [glass, frame](int u, int v) {
                return (u == 0 || u == 17 || u == 18 || u == 35 || v == 47) ? frame
                                                                            : shade(glass, 0.8);
              },
              false);
          paintOnWall(b, ex, ey, axis, sign, mid - 1.0, mid + 1.0, 2.7, 3.2,
                      makePoster(rng, vox(2.0, res), vox(0.5, res)), false);
        }
      }
    }
  // Trees on the grass, away from walks and buildings.
  std::vector<Eigen::Vector2d> trees;
  const int want = static_cast<int>(W * H / 45.0);
  for (int attempt = 0; attempt < want * 20 && static_cast<int>(trees.size()) < want; ++attempt) {
    const double x = rng.uniform(inner + 0.5, W - inner - 0.5),
                 y = rng.uniform(inner + 0.5, H - inner - 0.5);
    if (onWalk(x, y, 1.3) || std::hypot(x - px, y - py) < 5.0) continue;
    bool ok = true;
    for (const Rect& r : buildings) ok = ok && !r.grown(2.5).contains(x, y);
    for (const auto& t : trees) ok = ok && (t - Eigen::Vector2d(x, y)).norm() > 3.5;
    if (!ok) continue;
    trees.push_back({x, y});
    tree(b, snap(x, 0.05), snap(y, 0.05), rng, true);
  }
  // Street furniture along the walks: lamps, benches, bins, signs.
  for (std::size_t n = 0; n + 1 < walks.size(); ++n) {
    const Walk& w = walks[n];
    const Eigen::Vector2d dir = (w.c - w.a).normalized(), side(-dir.y(), dir.x());
    const double len = (w.c - w.a).norm();
    for (double s = rng.uniform(2.0, 6.0); s < len - 2.0; s += rng.uniform(7.0, 12.0)) {
      const double sgn = rng.chance(0.5) ? 1 : -1;
      const Eigen::Vector2d p = w.a + dir * s + side * sgn * (w.w / 2 + 0.45);
      bool clear = !onWalk(p.x(), p.y(), 0.35) && std::hypot(p.x() - px, p.y() - py) > 4.2;
      for (const Rect& r : buildings) clear = clear && !r.grown(0.8).contains(p.x(), p.y());
      for (const auto& t : trees) clear = clear && (t - p).norm() > 1.5;
      if (!clear) continue;
      const bool along_x = std::abs(dir.x()) > std::abs(dir.y());
      switch (rng.range(0, 3)) {
        case 0:
          lamp(b, snap(p.x(), 0.05), snap(p.y(), 0.05));
          break;
        case 1:
          bench(b, snap(p.x(), 0.05), snap(p.y(), 0.05), along_x, rng);
          break;
        case 2:
          b.cylinder(p.x(), p.y(), 0.25, 0, 0.9,
                     paint::byHeight(b.first(0.8), paint::solid(pick(rng, kAccentPaints)),
                                     paint::solid(rgb(40, 40, 40))));
          break;
        default:
          signPost(b, snap(p.x(), 0.05), snap(p.y(), 0.05), along_x, rng, res);
      }
    }
  }
  // The hedge all round.
  const Paint hedge_paint =
      paint::speckle(rgb(40, 95, 40), rgb(60, 120, 45), 0.3, 0.12, 2, rng.next());
  b.box({0, 0, 0, W, hedge, 1.2}, hedge_paint);
  b.box({0, H - hedge, 0, W, H, 1.2}, hedge_paint);
  b.box({0, 0, 0, hedge, H, 1.2}, hedge_paint);
  b.box({W - hedge, 0, 0, W, H, 1.2}, hedge_paint);
  return b.finish("campus");
}

// ---------------------------------------------------------------------------------------------
// Trail: a winding dirt trail across a forest; off the trail, trees, bushes, rocks and logs.

World trail(const GeneratorOptions& o, Rng& rng) {
  const double W = o.width, H = o.depth, res = o.resolution;
  WorldBuilder b(W, H, 8.0, res);
  const double edge = 1.0;
  b.ground({0, 0, W, H}, [s1 = rng.next(), s2 = rng.next()](int i, int j, int k) {
    const double h = hashUnit(i >> 2, j >> 2, 0, s1), l = hashUnit(i >> 1, j >> 1, 1, s2);
    std::uint32_t c = h < 0.4 ? rgb(95, 80, 55) : h < 0.75 ? rgb(80, 100, 50) : rgb(110, 95, 60);
    if (l < 0.08) c = rgb(150, 110, 50);  // leaf litter
    return shade(c, 0.9 + 0.2 * h);
  });
  // The trail's centre line: from the west edge to the east, meandering.
  std::vector<Eigen::Vector2d> line;
  double y = H / 2 + rng.uniform(-H / 6, H / 6), heading = 0;
  for (double x = edge + 0.5; x <= W - edge - 0.5; x += 0.5) {
    line.push_back({x, y});
    heading = std::clamp(heading + rng.uniform(-0.12, 0.12), -0.6, 0.6);
    y = std::clamp(y + 0.5 * std::tan(heading), edge + 3.0, H - edge - 3.0);
    if (y <= edge + 3.0 || y >= H - edge - 3.0) heading *= -0.5;
  }
  const double tw = snap(rng.uniform(2.6, 3.6), 0.2);
  auto trailDist = [&](double x, double yy) {
    double d = 1e9;
    const Eigen::Vector2d p(x, yy);
    for (std::size_t n = 0; n + 1 < line.size(); ++n)
      d = std::min(d, segDist(p, line[n], line[n + 1]));
    return d;
  };
  const std::uint64_t dirt_seed = rng.next();
  for (int j = 0; j < b.ny(); ++j)
    for (int i = 0; i < b.nx(); ++i) {
      const double x = (i + 0.5) * res, yy = (j + 0.5) * res;
      const double d = trailDist(x, yy);
      if (d < tw / 2 || (d < tw / 2 + 0.3 && hashUnit(i >> 1, j >> 1, 2, dirt_seed) < 0.5)) {
        const double h = hashUnit(i >> 1, j >> 1, 3, dirt_seed);
        b.setGround(i, j, shade(h < 0.1 ? rgb(120, 115, 105) : rgb(165, 135, 95), 0.9 + 0.2 * h));
      }
    }
  // Markers along the trail: posts with two coloured bands, each its own pair.
  for (double s = rng.uniform(3.0, 6.0); s < line.size() * 0.5 - 2; s += rng.uniform(6.0, 10.0)) {
    const std::size_t n = std::min(line.size() - 2, static_cast<std::size_t>(s / 0.5));
    const Eigen::Vector2d dir = (line[n + 1] - line[n]).normalized(), side(-dir.y(), dir.x());
    const Eigen::Vector2d p = line[n] + side * (rng.chance(0.5) ? 1 : -1) * (tw / 2 + 0.3);
    const std::uint32_t c1 = pick(rng, kAccentPaints), c2 = pick(rng, kBookColors);
    b.box({snap(p.x(), 0.05) - 0.05, snap(p.y(), 0.05) - 0.05, 0, snap(p.x(), 0.05) + 0.05,
           snap(p.y(), 0.05) + 0.05, 1.2},
          paint::byHeight(b.first(0.9), paint::solid(rgb(120, 100, 70)),
                          paint::byHeight(b.first(1.05), paint::solid(c1), paint::solid(c2))));
  }
  signPost(b, line.front().x() + 1.0, line.front().y() + tw / 2 + 0.6, true, rng, res);
  // Forest off the trail.
  std::vector<Eigen::Vector3d> placed;  // x, y, radius
  auto free = [&](double x, double yy, double r, double trail_margin) {
    if (trailDist(x, yy) < tw / 2 + r + trail_margin) return false;
    for (const auto& p : placed)
      if (std::hypot(p.x() - x, p.y() - yy) < p.z() + r) return false;
    return true;
  };
  const int want_trees = static_cast<int>(W * H / 16.0);
  for (int a = 0, n = 0; a < want_trees * 20 && n < want_trees; ++a) {
    const double x = rng.uniform(edge + 0.5, W - edge - 0.5),
                 yy = rng.uniform(edge + 0.5, H - edge - 0.5);
    if (!free(x, yy, 1.6, 0.5)) continue;
    placed.push_back({x, yy, 1.6});
    tree(b, snap(x, 0.05), snap(yy, 0.05), rng, true);
    ++n;
  }
  for (int a = 0, n = 0; a < 400 && n < static_cast<int>(W * H / 20.0); ++a) {
    const double x = rng.uniform(edge + 0.5, W - edge - 0.5),
                 yy = rng.uniform(edge + 0.5, H - edge - 0.5);
    const int kind = rng.range(0, 3);
    if (!free(x, yy, 0.9, kind == 1 ? 0.1 : 0.6)) continue;
    placed.push_back({x, yy, 0.9});
    if (kind == 0 || kind == 2)
      bush(b, x, yy, rng);
    else if (kind == 1)
      rock(b, x, yy, rng);
    else if (rng.chance(0.5)) {
      const double len = rng.uniform(1.5, 3.0);
      if (free(x + len / 2, yy, 0.5, 0.6) && free(x - len / 2, yy, 0.5, 0.6))
        b.lyingCylinder(0, x - len / 2, x + len / 2, yy, 0.2, rng.uniform(0.15, 0.22),
                        paint::stripes(rgb(100, 75, 50), rgb(80, 60, 40), 0, 2, 1));
    }
  }
  // The forest edge: a dense row of trunks and bushes all round.
  const Paint bark = paint::stripes(rgb(90, 65, 45), rgb(70, 50, 35), 0, 1, 1);
  auto edgeTree = [&](double x, double yy) {
    b.cylinder(x, yy, 0.25, 0, 3.0, bark);
    b.ellipsoid({x, yy, 3.2}, {1.0, 1.0, 0.8}, 0.12,
                paint::speckle(rgb(45, 100, 45), rgb(70, 130, 50), 0.3, 0.1, 2, 5));
  };
  for (double x = 0.3; x < W; x += 0.6) {
    edgeTree(x, 0.3);
    edgeTree(x, H - 0.3);
  }
  for (double yy = 0.3; yy < H; yy += 0.6) {
    edgeTree(0.3, yy);
    edgeTree(W - 0.3, yy);
  }
  return b.finish("trail");
}

}  // namespace

const std::vector<std::string>& worldStyleNames() {
  static const std::vector<std::string> names = {"office", "corridors", "warehouse", "campus",
                                                 "trail"};
  return names;
}

const char* toString(WorldStyle s) {
  switch (s) {
    case WorldStyle::kOffice:
      return "office";
    case WorldStyle::kCorridors:
      return "corridors";
    case WorldStyle::kWarehouse:
      return "warehouse";
    case WorldStyle::kCampus:
      return "campus";
    case WorldStyle::kTrail:
      return "trail";
  }
  return "?";
}

WorldStyle parseWorldStyle(const std::string& name) {
  const auto& names = worldStyleNames();
  for (std::size_t n = 0; n < names.size(); ++n)
    if (names[n] == name) return static_cast<WorldStyle>(n);
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : " | ") + n;
  throw InputError("unknown world style '" + name + "' (expected " + all + ")");
}

Eigen::Vector2d defaultWorldSize(WorldStyle s) {
  switch (s) {
    case WorldStyle::kOffice:
      return {20, 15};
    case WorldStyle::kCorridors:
      return {24, 18};
    case WorldStyle::kWarehouse:
      return {24, 18};
    case WorldStyle::kCampus:
      return {32, 32};
    case WorldStyle::kTrail:
      return {36, 18};
  }
  return {20, 15};
}

World generateWorld(const GeneratorOptions& in) {
  GeneratorOptions o = in;
  const Eigen::Vector2d d = defaultWorldSize(o.style);
  if (o.width <= 0) o.width = d.x();
  if (o.depth <= 0) o.depth = d.y();
  auto bad = [](const std::string& what, double got) {
    std::ostringstream os;
    os << what << ", got " << got;
    throw InputError(os.str());
  };
  for (double side : {o.width, o.depth})
    if (!(side >= kMinWorldSide && side <= kMaxWorldSide))
      bad("world size: each side must be " + std::to_string(int(kMinWorldSide)) + " to " +
              std::to_string(int(kMaxWorldSide)) + " m",
          side);
  if (!(o.resolution >= kMinResolution && o.resolution <= kMaxResolution))
    bad("world resolution: expected 0.02 to 0.2 m", o.resolution);
  o.width = snap(o.width, 0.2);
  o.depth = snap(o.depth, 0.2);
  Rng rng(mix64(o.seed) ^ mix64(static_cast<std::uint64_t>(o.style) + 0x57u));
  switch (o.style) {
    case WorldStyle::kOffice:
      return office(o, rng);
    case WorldStyle::kCorridors:
      return corridors(o, rng);
    case WorldStyle::kWarehouse:
      return warehouse(o, rng);
    case WorldStyle::kCampus:
      return campus(o, rng);
    case WorldStyle::kTrail:
      return trail(o, rng);
  }
  throw InputError("unknown world style");
}

}  // namespace gnm::sim
