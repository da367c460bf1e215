// Procedural worlds. Structural lengths are multiples of 0.1 m and walls start on even voxel
// indices at the default 5 cm resolution, so that surfaces of one colour cell prune to single
// octree nodes and the .ot files stay small. Every random choice comes from one seeded Rng in
// a fixed order: same options, same world. The styles are in robots/sim/styles/, one a file.
#include "robots/sim/world_generator.h"

#include <cmath>
#include <sstream>

#include "core/errors.h"
#include "robots/sim/world_parts.h"

namespace gnm::sim {
namespace {

const WorldStyleEntry& styleOf(const std::string& name) {
  const WorldStyleRegistry& styles = worldStyleRegistry();
  if (const WorldStyleEntry* entry = styles.find(name)) return *entry;
  std::string all;
  for (const auto& n : styles.names()) all += (all.empty() ? "" : " | ") + n;
  throw InputError("unknown world style '" + name + "' (expected " + all + ")");
}

}  // namespace

const WorldStyleRegistry& worldStyleRegistry() {
  static const WorldStyleRegistry registry = [] {
    WorldStyleRegistry r("world style");
    registerOfficeStyle(r);
    registerCorridorsStyle(r);
    registerWarehouseStyle(r);
    registerCampusStyle(r);
    registerTrailStyle(r);
    return r;
  }();
  return registry;
}

const std::vector<std::string>& worldStyleNames() { return worldStyleRegistry().names(); }

std::string parseWorldStyle(const std::string& name) {
  styleOf(name);
  return name;
}

Eigen::Vector2d defaultWorldSize(const std::string& style) { return styleOf(style).default_size; }

World generateWorld(const GeneratorOptions& in) {
  GeneratorOptions o = in;
  const WorldStyleEntry& style = styleOf(o.style);
  const Eigen::Vector2d d = style.default_size;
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
  o.width = world_parts::snap(o.width, 0.2);
  o.depth = world_parts::snap(o.depth, 0.2);
  Rng rng(mix64(o.seed) ^ mix64(style.stream + 0x57u));
  return style.generate(o, rng);
}

}  // namespace gnm::sim
