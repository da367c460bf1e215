#pragma once

// The pieces the procedural world styles share (robots/sim/styles/): palettes, pictures painted
// onto walls, furniture, fixtures and outdoor props. Each piece draws its random choices from
// the Rng it is given, in a fixed order, so a style that calls them in a fixed order keeps its
// worlds from one build to the next.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>

#include "robots/sim/color.h"
#include "robots/sim/rng.h"
#include "robots/sim/world_builder.h"

namespace gnm::sim::world_parts {

using Picture = std::function<std::uint32_t(int u, int v)>;

inline constexpr double kPi = std::numbers::pi;

template <std::size_t N>
std::uint32_t pick(Rng& rng, const std::uint32_t (&options)[N]) {
  return options[rng.range(0, static_cast<int>(N) - 1)];
}

inline double snap(double v, double step) { return std::round(v / step) * step; }

// A length in whole voxels (rounded: 0.6 / 0.05 is 11.999...).
inline int vox(double metres, double res) { return static_cast<int>(std::lround(metres / res)); }

// Interior walls are kWall thick, centred on a multiple of 0.1 m: at 5 cm voxels, four layers
// starting on an even index, two painted from each side (see recolorFacesToward).
inline constexpr double kWall = 0.2;

inline double wallLine(double v) { return std::round(v / 0.1) * 0.1; }

inline constexpr std::uint32_t kWallPaints[] = {
    rgb(222, 214, 196), rgb(196, 210, 222), rgb(210, 222, 196), rgb(232, 220, 180),
    rgb(200, 200, 204), rgb(226, 196, 180), rgb(180, 200, 190), rgb(236, 230, 214),
    rgb(170, 190, 214), rgb(214, 186, 206)};

inline constexpr std::uint32_t kAccentPaints[] = {
    rgb(150, 60, 50), rgb(50, 90, 140),  rgb(60, 120, 80),   rgb(170, 120, 40),
    rgb(90, 70, 120), rgb(40, 110, 120), rgb(120, 120, 130), rgb(160, 80, 110)};

inline constexpr std::uint32_t kFloorColors[] = {
    rgb(120, 100, 80), rgb(90, 95, 110),  rgb(140, 130, 110), rgb(100, 120, 110),
    rgb(150, 110, 80), rgb(110, 90, 100), rgb(130, 140, 150), rgb(80, 80, 85)};

inline constexpr std::uint32_t kWood[] = {rgb(150, 105, 65), rgb(120, 80, 50), rgb(175, 135, 90),
                                          rgb(95, 65, 45)};

inline constexpr std::uint32_t kFurniture[] = {
    rgb(70, 70, 75),    rgb(180, 180, 185), rgb(140, 100, 60), rgb(60, 80, 120),
    rgb(200, 190, 170), rgb(120, 50, 40),   rgb(50, 100, 70),  rgb(90, 90, 60)};

inline constexpr std::uint32_t kBookColors[] = {
    rgb(160, 40, 40),   rgb(40, 70, 150), rgb(200, 170, 60), rgb(40, 120, 60),
    rgb(220, 220, 210), rgb(30, 30, 30),  rgb(130, 70, 140), rgb(210, 110, 40)};

inline constexpr std::uint32_t kLight = rgb(250, 248, 232);

inline constexpr std::uint32_t kCeiling = rgb(232, 230, 224);

// Walks from (x, y) along +-axis at height z until a solid voxel: that voxel's index on the
// axis, or -1 if none within the world.
int findFace(const WorldBuilder& b, double x, double y, int axis, int sign, double z);

// Paints a picture onto the wall face met walking from (x, y) along +-axis: u spans [u0, u1)
// along the wall, z spans [z0, z1). Only face voxels (solid, with free space toward the walker)
// are painted; when `whole` is set nothing is painted unless nearly all of the area is face
// (so pictures never straddle a door). Returns whether it painted.
bool paintOnWall(WorldBuilder& b, double x, double y, int axis, int sign, double u0, double u1,
                 double z0, double z1, const Picture& pic, bool whole = true);

// A door leaf: panel colour with a frame, a handle on one side at 1 m.
Picture doorPicture(std::uint32_t leaf, std::uint32_t frame, int w, int h, double res);

// Windows in a facade: rows of framed glass panes.
Picture windowPicture(std::uint32_t glass, std::uint32_t frame);

// Furniture and fixtures.

void desk(WorldBuilder& b, const Rect& r, double h, std::uint32_t top, std::uint32_t legs,
          Rng& rng);

void cabinet(WorldBuilder& b, const Rect& r, double h, std::uint32_t c);

void bookshelf(WorldBuilder& b, const Rect& r, double h, Rng& rng);

void plant(WorldBuilder& b, double x, double y, Rng& rng);

void sofa(WorldBuilder& b, const Rect& r, bool back_low_y, bool along_x, std::uint32_t c);

void pillar(WorldBuilder& b, double x, double y, double half, double h, bool round, const Paint& p);

Paint pillarPaint(Rng& rng, double res);

// A wall's interior finish, chosen per room.
Paint wallPaint(Rng& rng, double res, std::uint64_t seed);

Paint floorPaint(Rng& rng, double res, std::uint64_t seed);

void ceilingWithLights(WorldBuilder& b, const Rect& area, double z, double spacing, Rng& rng,
                       double res);

// Outdoor pieces.

void tree(WorldBuilder& b, double x, double y, Rng& rng, bool conifer_ok);

void bush(WorldBuilder& b, double x, double y, Rng& rng);

void rock(WorldBuilder& b, double x, double y, Rng& rng);

void signPost(WorldBuilder& b, double x, double y, bool along_x, Rng& rng, double res);

void lamp(WorldBuilder& b, double x, double y);

void bench(WorldBuilder& b, double x, double y, bool along_x, Rng& rng);

// Distance from a point to a segment.
double segDist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& c);

}  // namespace gnm::sim::world_parts
