// Warehouse: racks in rows with aisles, a loading area with dock doors and pallets.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robots/sim/world_generator.h"
#include "robots/sim/world_parts.h"

namespace gnm::sim {
namespace {

using namespace world_parts;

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

}  // namespace

void registerWarehouseStyle(WorldStyleRegistry& registry) {
  WorldStyleEntry entry;
  entry.summary = "a hall with rows of pallet racks, aisles, floor markings, dock doors";
  entry.default_size = {24, 18};
  entry.stream = 2;
  entry.generate = warehouse;
  registry.add("warehouse", std::move(entry));
}

}  // namespace gnm::sim
