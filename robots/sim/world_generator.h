#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/registry.h"
#include "robots/sim/rng.h"
#include "robots/sim/world.h"

namespace gnm::sim {

struct GeneratorOptions {
  std::string style = "office";  // a name in worldStyleRegistry()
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

// One procedural world style, indoor or outdoor.
struct WorldStyleEntry {
  std::string summary;           // one line: what its worlds hold
  Eigen::Vector2d default_size;  // width (x) and depth (y) in metres when none is given
  // Salts the style's random stream. Fixed per style, so that a seed keeps its world.
  std::uint64_t stream = 0;
  // The world for options already checked (size snapped to 0.2 m), drawing from `rng` only.
  std::function<World(const GeneratorOptions&, Rng& rng)> generate;
};

using WorldStyleRegistry = Registry<WorldStyleEntry>;

// Every style, in the order listed to users. Each registers itself from its own file under
// robots/sim/styles/.
const WorldStyleRegistry& worldStyleRegistry();
void registerOfficeStyle(WorldStyleRegistry& registry);
void registerCorridorsStyle(WorldStyleRegistry& registry);
void registerWarehouseStyle(WorldStyleRegistry& registry);
void registerCampusStyle(WorldStyleRegistry& registry);
void registerTrailStyle(WorldStyleRegistry& registry);

const std::vector<std::string>& worldStyleNames();  // "office", "corridors", ...
// The name when a style has it; InputError naming the styles otherwise.
std::string parseWorldStyle(const std::string& name);
// Width (x) and depth (y) in metres a style uses when none is given; InputError when unknown.
Eigen::Vector2d defaultWorldSize(const std::string& style);

// A world from a style and a seed: the same options give the same voxels, on any machine. The
// world covers [0, width) x [0, depth) with its ground at z = 0, walled or hedged all round.
// Throws InputError for out-of-range options.
World generateWorld(const GeneratorOptions& options);

}  // namespace gnm::sim
