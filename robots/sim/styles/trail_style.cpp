// Trail: a winding dirt trail across a forest; off the trail, trees, bushes, rocks and logs.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robots/sim/world_generator.h"
#include "robots/sim/world_parts.h"

namespace gnm::sim {
namespace {

using namespace world_parts;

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

void registerTrailStyle(WorldStyleRegistry& registry) {
  WorldStyleEntry entry;
  entry.summary = "an off-road trail through a forest of trees, bushes, rocks and logs";
  entry.default_size = {36, 18};
  entry.stream = 4;
  entry.generate = trail;
  registry.add("trail", std::move(entry));
}

}  // namespace gnm::sim
