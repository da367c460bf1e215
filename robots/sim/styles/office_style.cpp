// Office: binary space partition into rooms; every split wall gets a door, so all rooms connect.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robots/sim/world_generator.h"
#include "robots/sim/world_parts.h"

namespace gnm::sim {
namespace {

using namespace world_parts;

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

}  // namespace

void registerOfficeStyle(WorldStyleRegistry& registry) {
  WorldStyleEntry entry;
  entry.summary = "a floor of rooms split by walls with doors; furniture, posters, ceiling lights";
  entry.default_size = {20, 15};
  entry.stream = 0;
  entry.generate = office;
  registry.add("office", std::move(entry));
}

}  // namespace gnm::sim
