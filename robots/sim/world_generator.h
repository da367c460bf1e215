#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "robots/sim/world.h"

namespace gnm::sim {

// Procedural world styles, indoor and outdoor.
enum class WorldStyle {
  kOffice,     // a floor of rooms split by walls with doors; furniture, posters, ceiling lights
  kCorridors,  // a network of long corridors (colour-coded wings), closed doors, signs, lobbies
  kWarehouse,  // a hall with rows of pallet racks, aisles, floor markings, dock doors
  kCampus,     // sidewalks on grass between buildings with windows; trees, lamps, benches, signs
  kTrail,      // an off-road trail through a forest of trees, bushes, rocks and logs
};

const std::vector<std::string>& worldStyleNames();  // "office", "corridors", ...
const char* toString(WorldStyle style);
// InputError naming the styles when unknown.
WorldStyle parseWorldStyle(const std::string& name);
// Width (x) and depth (y) in metres a style uses when none is given.
Eigen::Vector2d defaultWorldSize(WorldStyle style);

struct GeneratorOptions {
  WorldStyle style = WorldStyle::kOffice;
  std::uint64_t seed = 1;
  double width = 0;  // metres along x; 0 = the style's default
  double depth = 0;  // metres along y; 0 = the style's default
  double resolution = 0.05;
};

// Limits on a generated world's size (metres per side) and resolution (metres).
constexpr double kMinWorldSide = 6.0;
constexpr double kMaxWorldSide = 200.0;
constexpr double kMinResolution = 0.02;
constexpr double kMaxResolution = 0.2;

// A world from a style and a seed: the same options give the same voxels, on any machine. The
// world covers [0, width) x [0, depth) with its ground at z = 0, walled or hedged all round.
// Throws InputError for out-of-range options.
World generateWorld(const GeneratorOptions& options);

}  // namespace gnm::sim
