// Campus: a grid of sidewalks on grass; buildings in the blocks; trees, lamps, benches, signs.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robots/sim/world_generator.h"
#include "robots/sim/world_parts.h"

namespace gnm::sim {
namespace {

using namespace world_parts;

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

}  // namespace

void registerCampusStyle(WorldStyleRegistry& registry) {
  WorldStyleEntry entry;
  entry.summary = "sidewalks on grass between buildings with windows; trees, lamps, benches, signs";
  entry.default_size = {32, 32};
  entry.stream = 3;
  entry.generate = campus;
  registry.add("campus", std::move(entry));
}

}  // namespace gnm::sim
