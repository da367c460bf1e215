// Corridors: a lattice of long corridors along a random spanning tree plus a few loops.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robots/sim/world_generator.h"
#include "robots/sim/world_parts.h"

namespace gnm::sim {
namespace {

using namespace world_parts;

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

}  // namespace

void registerCorridorsStyle(WorldStyleRegistry& registry) {
  WorldStyleEntry entry;
  entry.summary = "a network of long corridors (colour-coded wings), closed doors, signs, lobbies";
  entry.default_size = {24, 18};
  entry.stream = 1;
  entry.generate = corridors;
  registry.add("corridors", std::move(entry));
}

}  // namespace gnm::sim
