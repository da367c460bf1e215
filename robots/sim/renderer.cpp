#include "robots/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "core/errors.h"
#include "robots/sim/rng.h"

namespace gnm::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMaxPinholeFovDeg = 170.0;
constexpr double kMaxFisheyeFovDeg = 200.0;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::uint32_t kSkyHorizon = rgb(198, 214, 232);
constexpr std::uint32_t kSkyZenith = rgb(96, 142, 206);
constexpr std::uint32_t kHaze = rgb(176, 182, 188);
constexpr std::uint32_t kOutsideGround = rgb(118, 110, 96);
constexpr std::uint64_t kJitterSeed = 0x5eedf00d;
// Brightness of a face by the direction it faces: +x, -x, +y, -y, +z (top), -z (underside).
constexpr double kFaceLight[6] = {0.86, 0.78, 0.72, 0.66, 1.0, 0.62};

constexpr int kMinJump = 5;         // jump only when it skips at least four bricks
constexpr float kJumpBack = 0.25f;  // voxels: land this far before the empty cube's face
constexpr int kMaxSkip = 64;        // bricks; distances are capped here
constexpr double kStartBack = 0.5;  // voxels: rays start this much inside the free sphere

// floor() without a libm call (the default x86-64 target has no SSE4.1 round instruction).
inline int fastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

struct LocalHit {
  float t;
  int v[3];
  int axis;
  std::uint32_t color;
};

// Two-level DDA in grid-local voxel units (voxel (0,0,0) is the cube [0,1)^3). Returns true and
// fills `hit` at the first occupied voxel with entry parameter t < t_end. Written with one
// scalar per axis so that the loop state stays in registers; bricks are tested through their
// occupancy masks and colours read only for the voxel hit. `cells` is the brick table with
// empty bricks holding -(Chebyshev distance in bricks to the nearest occupied one): in open
// space the ray jumps across that cube of empty bricks, landing just inside its face and
// stepping on from there.
inline bool traceLocal(const VoxelGrid& g, const std::int32_t* cells, const float o[3],
                       const float d[3], float t_start, float t_end, LocalHit* hit) {
  constexpr int B = VoxelGrid::kBrick;
  const int sx = g.size().x(), sy = g.size().y(), sz = g.size().z();
  const int nbx = g.bricks().x(), nby = g.bricks().y(), nbz = g.bricks().z();
  float inv[3];
  float t0 = t_start, t1 = t_end;
  int entry_axis = -1;
  const int size[3] = {sx, sy, sz};
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      inv[a] = kInf;
      if (o[a] < 0.0f || o[a] >= static_cast<float>(size[a])) return false;
      continue;
    }
    inv[a] = 1.0f / d[a];
    float ta = (0.0f - o[a]) * inv[a], tb = (static_cast<float>(size[a]) - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      t0 = ta;
      entry_axis = a;
    }
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return false;

  const int stx = d[0] > 0 ? 1 : (d[0] < 0 ? -1 : 0);
  const int sty = d[1] > 0 ? 1 : (d[1] < 0 ? -1 : 0);
  const int stz = d[2] > 0 ? 1 : (d[2] < 0 ? -1 : 0);
  const float ax = std::abs(inv[0]), ay = std::abs(inv[1]), az = std::abs(inv[2]);
  // Next boundary crossing along an axis for a cell index c of a given size.
  auto next = [](int c, int step, int cell, float oa, float inva) {
    if (step > 0) return (static_cast<float>((c + 1) * cell) - oa) * inva;
    if (step < 0) return (static_cast<float>(c * cell) - oa) * inva;
    return kInf;
  };
  auto cellAt = [](float p, int size) { return std::clamp(fastFloor(p), 0, size - 1); };
  int bx = cellAt(o[0] + d[0] * t0, sx) >> VoxelGrid::kBrickBits;
  int by = cellAt(o[1] + d[1] * t0, sy) >> VoxelGrid::kBrickBits;
  int bz = cellAt(o[2] + d[2] * t0, sz) >> VoxelGrid::kBrickBits;
  float nbtx = next(bx, stx, B, o[0], inv[0]), nbty = next(by, sty, B, o[1], inv[1]),
        nbtz = next(bz, stz, B, o[2], inv[2]);
  const float dbx = B * ax, dby = B * ay, dbz = B * az;
  const std::ptrdiff_t row = nbx, layer = static_cast<std::ptrdiff_t>(nbx) * nby;
  std::ptrdiff_t slot = bz * layer + by * row + bx;
  float tc = t0;
  for (;;) {
    int ab;
    float tb_next;
    if (nbtx < nbty) {
      ab = nbtx < nbtz ? 0 : 2;
    } else {
      ab = nbty < nbtz ? 1 : 2;
    }
    tb_next = ab == 0 ? nbtx : ab == 1 ? nbty : nbtz;
    const std::int32_t id = cells[slot];
    if (id <= -kMinJump) {
      const int r = -id - 1;  // bricks within r of this one are all empty
      const float ex = stx > 0   ? (static_cast<float>((bx + r + 1) * B) - o[0]) * inv[0]
                       : stx < 0 ? (static_cast<float>((bx - r) * B) - o[0]) * inv[0]
                                 : kInf;
      const float ey = sty > 0   ? (static_cast<float>((by + r + 1) * B) - o[1]) * inv[1]
                       : sty < 0 ? (static_cast<float>((by - r) * B) - o[1]) * inv[1]
                                 : kInf;
      const float ez = stz > 0   ? (static_cast<float>((bz + r + 1) * B) - o[2]) * inv[2]
                       : stz < 0 ? (static_cast<float>((bz - r) * B) - o[2]) * inv[2]
                                 : kInf;
      const float t_out = std::min({ex, ey, ez});
      if (t_out >= t1) return false;
      // Land a little before the cube's face (still in empty space), then step on normally.
      const float t_land = std::max(tc, t_out - kJumpBack);
      if (t_land > tc + 1.0f) {
        tc = t_land;
        bx = cellAt(o[0] + d[0] * tc, sx) >> VoxelGrid::kBrickBits;
        by = cellAt(o[1] + d[1] * tc, sy) >> VoxelGrid::kBrickBits;
        bz = cellAt(o[2] + d[2] * tc, sz) >> VoxelGrid::kBrickBits;
        nbtx = next(bx, stx, B, o[0], inv[0]);
        nbty = next(by, sty, B, o[1], inv[1]);
        nbtz = next(bz, stz, B, o[2], inv[2]);
        slot = bz * layer + by * row + bx;
        entry_axis = ex <= ey && ex <= ez ? 0 : ey <= ez ? 1 : 2;
        continue;
      }
    }
    if (id >= 0) {
      const float tb_exit = std::min(tb_next, t1);
      const std::uint64_t* mask = g.brickMask(id);
      const int lox = bx * B, loy = by * B, loz = bz * B;
      int vx = std::clamp(fastFloor(o[0] + d[0] * tc), lox, std::min(lox + B, sx) - 1);
      int vy = std::clamp(fastFloor(o[1] + d[1] * tc), loy, std::min(loy + B, sy) - 1);
      int vz = std::clamp(fastFloor(o[2] + d[2] * tc), loz, std::min(loz + B, sz) - 1);
      float tx = next(vx, stx, 1, o[0], inv[0]), ty = next(vy, sty, 1, o[1], inv[1]),
            tz = next(vz, stz, 1, o[2], inv[2]);
      float tt = tc;
      int face = entry_axis;
      for (;;) {
        const int vslot = VoxelGrid::voxelSlot(vx, vy, vz);
        if ((mask[vslot >> 6] >> (vslot & 63)) & 1u) {
          hit->t = tt;
          hit->v[0] = vx;
          hit->v[1] = vy;
          hit->v[2] = vz;
          hit->axis = face < 0 ? 2 : face;
          hit->color = g.brickVoxels(id)[vslot];
          return true;
        }
        if (tx < ty && tx < tz) {
          tt = tx;
          if (tt >= tb_exit) break;
          vx += stx;
          if ((vx >> VoxelGrid::kBrickBits) != bx) break;
          face = 0;
          tx += ax;
        } else if (ty < tz) {
          tt = ty;
          if (tt >= tb_exit) break;
          vy += sty;
          if ((vy >> VoxelGrid::kBrickBits) != by) break;
          face = 1;
          ty += ay;
        } else {
          tt = tz;
          if (tt >= tb_exit) break;
          vz += stz;
          if ((vz >> VoxelGrid::kBrickBits) != bz) break;
          face = 2;
          tz += az;
        }
      }
    }
    if (tb_next >= t1) return false;
    tc = tb_next;
    entry_axis = ab;
    if (ab == 0) {
      bx += stx;
      if (bx < 0 || bx >= nbx) return false;
      slot += stx;
      nbtx += dbx;
    } else if (ab == 1) {
      by += sty;
      if (by < 0 || by >= nby) return false;
      slot += sty * row;
      nbty += dby;
    } else {
      bz += stz;
      if (bz < 0 || bz >= nbz) return false;
      slot += stz * layer;
      nbtz += dbz;
    }
  }
}

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

void Renderer::checkSupported(const CameraConfig& c, const std::string& where) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw InputError(where + ": camera." + key + ": " + what);
  };
  if (c.width < 1 || c.width > kMaxSide)
    fail("width", "the simulator renders 1 to " + std::to_string(kMaxSide) +
                      " pixels a side, got " + std::to_string(c.width));
  if (c.height < 1 || c.height > kMaxSide)
    fail("height", "the simulator renders 1 to " + std::to_string(kMaxSide) +
                       " pixels a side, got " + std::to_string(c.height));
  if (c.model == CameraModel::kPinhole && !(c.fov_deg > 0 && c.fov_deg <= kMaxPinholeFovDeg))
    fail("fov_deg", "the simulator's pinhole camera takes a fov in (0, " + fmt(kMaxPinholeFovDeg) +
                        "] degrees, got " + fmt(c.fov_deg) +
                        " (use model: fisheye for wider lenses)");
  if (c.model == CameraModel::kFisheye && !(c.fov_deg > 0 && c.fov_deg <= kMaxFisheyeFovDeg))
    fail("fov_deg", "the simulator's equidistant fisheye takes a fov in (0, " +
                        fmt(kMaxFisheyeFovDeg) + "] degrees, got " + fmt(c.fov_deg));
  if (!(c.mount_height >= 0))
    fail("mount_height",
         "the camera must be at or above the ground (>= 0 m), got " + fmt(c.mount_height) + " m");
  if (!(c.pitch_deg >= -90 && c.pitch_deg <= 90))
    fail("pitch_deg", "expected a pitch in [-90, 90] degrees, got " + fmt(c.pitch_deg));
}

Renderer::Renderer(const World& world, const CameraConfig& camera, RenderOptions options,
                   const std::string& where)
    : world_(world), camera_(camera), options_(options) {
  checkSupported(camera, where);
  options_.threads = std::max(1, options_.threads);
  options_.supersample = std::clamp(options_.supersample, 1, 4);
  if (options_.fog_distance > 0) {
    // 1 - exp(-d / fog_distance), tabulated every few centimetres up to the maximum range.
    constexpr int kFogSteps = 2048;
    fog_scale_ = static_cast<float>(kFogSteps / options_.max_range);
    fog_.resize(kFogSteps + 2);
    for (int n = 0; n < kFogSteps + 2; ++n)
      fog_[n] = static_cast<float>(1.0 - std::exp(-(n / fog_scale_) / options_.fog_distance));
  }
  buildSkip();
  width_ = camera.width * options_.supersample;
  height_ = camera.height * options_.supersample;
  rays_.resize(static_cast<std::size_t>(width_) * height_ * 3);
  const double s = options_.supersample;
  for (int v = 0; v < height_; ++v)
    for (int u = 0; u < width_; ++u) {
      const Eigen::Vector3d r = pixelRay((u + 0.5) / s - 0.5, (v + 0.5) / s - 0.5);
      float* out = &rays_[(static_cast<std::size_t>(v) * width_ + u) * 3];
      out[0] = static_cast<float>(r.x());
      out[1] = static_cast<float>(r.y());
      out[2] = static_cast<float>(r.z());
    }
}

void Renderer::buildSkip() {
  // Multi-source breadth-first search from the occupied bricks over the 26-neighbourhood:
  // each empty brick learns its Chebyshev distance (in bricks) to the nearest occupied one.
  const VoxelGrid& g = world_.solid();
  const int nx = g.bricks().x(), ny = g.bricks().y(), nz = g.bricks().z();
  const std::size_t n = static_cast<std::size_t>(nx) * ny * nz;
  std::vector<std::uint8_t> skip_(n, static_cast<std::uint8_t>(kMaxSkip));
  std::vector<std::int32_t> frontier;
  for (std::size_t s = 0; s < n; ++s)
    if (g.brickTable()[s] >= 0) {
      skip_[s] = 0;
      frontier.push_back(static_cast<std::int32_t>(s));
    }
  for (int dist = 1; dist < kMaxSkip && !frontier.empty(); ++dist) {
    std::vector<std::int32_t> next;
    for (const std::int32_t s : frontier) {
      const int x = s % nx, y = (s / nx) % ny, z = s / (nx * ny);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int a = x + dx, b = y + dy, c = z + dz;
            if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
            const std::size_t t = (static_cast<std::size_t>(c) * ny + b) * nx + a;
            if (skip_[t] <= dist) continue;
            skip_[t] = static_cast<std::uint8_t>(dist);
            next.push_back(static_cast<std::int32_t>(t));
          }
    }
    frontier.swap(next);
  }
  cells_.resize(n);
  for (std::size_t s = 0; s < n; ++s)
    cells_[s] = g.brickTable()[s] >= 0 ? g.brickTable()[s] : -static_cast<std::int32_t>(skip_[s]);
}

Eigen::Vector3d Renderer::pixelRay(double u, double v) const {
  // Offsets from the image centre, in output pixels, of the pixel centre (u + 0.5, v + 0.5).
  const double px = u + 0.5 - camera_.width / 2.0;
  const double py = v + 0.5 - camera_.height / 2.0;
  const double half_fov = camera_.fov_deg * kDeg / 2.0;
  if (camera_.model == CameraModel::kPinhole) {
    const double f = (camera_.width / 2.0) / std::tan(half_fov);
    return Eigen::Vector3d(f, -px, -py).normalized();
  }
  const double f = (camera_.width / 2.0) / half_fov;
  const double r = std::hypot(px, py);
  const double theta = r / f;
  if (theta > std::numbers::pi) return Eigen::Vector3d::Zero();
  if (r < 1e-12) return Eigen::Vector3d(1, 0, 0);
  const double s = std::sin(theta);
  return Eigen::Vector3d(std::cos(theta), -s * px / r, -s * py / r);
}

Eigen::Isometry3d Renderer::cameraPose(const Pose2& base) const {
  const double c = std::cos(base.yaw()), s = std::sin(base.yaw());
  const Eigen::Vector3d pos(base.x() + c * camera_.offset.x() - s * camera_.offset.y(),
                            base.y() + s * camera_.offset.x() + c * camera_.offset.y(),
                            camera_.mount_height);
  const Eigen::Matrix3d rot =
      (Eigen::AngleAxisd(base.yaw() + camera_.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(camera_.pitch_deg * kDeg, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = rot;
  iso.translation() = pos;
  return iso;
}

RayHit Renderer::trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  return trace(origin, dir, 0.0);
}

double Renderer::freeRadius(const Eigen::Vector3d& p) const {
  // The brick table knows how many rings of bricks around the point's brick are empty (d: a
  // brick in ring n is at least (n - 1) bricks away). The voxels of the next few rings give the
  // exact distance; beyond those, the rings' own bound does.
  const VoxelGrid& g = world_.solid();
  const double res = g.resolution();
  constexpr int B = VoxelGrid::kBrick;
  constexpr int kExactRings = 3;  // rings of bricks searched voxel by voxel
  constexpr int kFarRing = 6;     // nearer than this many bricks: search; farther: the bound
  const Eigen::Vector3d q = p / res - g.minIndex().cast<double>();  // grid-local voxel units
  const Eigen::Vector3i nb = g.bricks();
  const Eigen::Vector3i c(static_cast<int>(std::floor(q.x() / B)),
                          static_cast<int>(std::floor(q.y() / B)),
                          static_cast<int>(std::floor(q.z() / B)));
  const double cap = options_.max_range / res;
  auto inGrid = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < nb.x() && y < nb.y() && z < nb.z();
  };
  int d = 0;  // empty rings around the point's brick
  if (inGrid(c.x(), c.y(), c.z())) {
    const std::int32_t cell =
        cells_[(static_cast<std::size_t>(c.z()) * nb.y() + c.y()) * nb.x() + c.x()];
    d = cell >= 0 ? 0 : -cell;
  } else {
    return 0.0;  // outside the grid: no shortcut
  }
  if (d >= kFarRing) return std::min(cap, static_cast<double>((d - 1) * B)) * res;
  double best = cap;
  auto visitBrick = [&](int bx, int by, int bz) {
    if (!inGrid(bx, by, bz)) return;
    const std::int32_t id =
        g.brickTable()[(static_cast<std::size_t>(bz) * nb.y() + by) * nb.x() + bx];
    if (id < 0) return;
    const std::uint64_t* mask = g.brickMask(id);
    for (int s = 0; s < VoxelGrid::kBrickVoxels; ++s) {
      if (!((mask[s >> 6] >> (s & 63)) & 1u)) continue;
      const int vx = bx * B + (s & (B - 1)), vy = by * B + ((s >> VoxelGrid::kBrickBits) & (B - 1)),
                vz = bz * B + (s >> (2 * VoxelGrid::kBrickBits));
      const double dx = std::max({vx - q.x(), 0.0, q.x() - (vx + 1)});
      const double dy = std::max({vy - q.y(), 0.0, q.y() - (vy + 1)});
      const double dz = std::max({vz - q.z(), 0.0, q.z() - (vz + 1)});
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  };
  int last = d - 1;
  for (int n = d; n < d + kExactRings && (n - 1) * B < best; ++n) {
    // The surface of the cube of bricks at Chebyshev distance n.
    for (int dz = -n; dz <= n; ++dz)
      for (int dy = -n; dy <= n; ++dy) {
        const bool face = std::abs(dz) == n || std::abs(dy) == n;
        for (int dx = -n; dx <= n; dx += face || n == 0 ? 1 : 2 * n)
          visitBrick(c.x() + dx, c.y() + dy, c.z() + dz);
      }
    last = n;
  }
  // Bricks beyond the last ring searched are at least `last` bricks away.
  return std::min(best, static_cast<double>(std::max(0, last) * B)) * res;
}

RayHit Renderer::trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                       double t_start) const {
  if (dir.squaredNorm() < 0.5) return RayHit{};  // no ray
  const VoxelGrid& g = world_.solid();
  const double res = g.resolution();
  const float o[3] = {static_cast<float>(origin.x() / res - g.minIndex().x()),
                      static_cast<float>(origin.y() / res - g.minIndex().y()),
                      static_cast<float>(origin.z() / res - g.minIndex().z())};
  const float d[3] = {static_cast<float>(dir.x()), static_cast<float>(dir.y()),
                      static_cast<float>(dir.z())};
  return traceVoxels(o, static_cast<float>(origin.z() / res), d,
                     static_cast<float>(std::max(0.0, t_start / res - kStartBack)));
}

RayHit Renderer::traceVoxels(const float o[3], float height, const float d[3], float t0) const {
  // Grid-local voxel units throughout; `height` is the origin's height above the ground in voxels.
  const VoxelGrid& g = world_.solid();
  const double res = g.resolution();
  RayHit hit;
  const float range = static_cast<float>(options_.max_range / res);
  const bool to_ground = d[2] < 0 && height >= 0;
  const float t_ground = to_ground ? -height / d[2] : kInf;
  LocalHit lh;
  if (traceLocal(g, cells_.data(), o, d, t0, std::min(range, t_ground), &lh)) {
    hit.kind = RayHit::Kind::kVoxel;
    hit.distance = lh.t * res;
    hit.voxel = Eigen::Vector3i(lh.v[0], lh.v[1], lh.v[2]) + g.minIndex();
    hit.color = lh.color;
    hit.face_axis = lh.axis;  // the entered face points against the ray along this axis
    return hit;
  }
  if (to_ground && t_ground <= range) {
    const float px = o[0] + d[0] * t_ground, py = o[1] + d[1] * t_ground;
    const int i = fastFloor(px) + g.minIndex().x(), j = fastFloor(py) + g.minIndex().y();
    hit.kind = RayHit::Kind::kGround;
    hit.distance = t_ground * res;
    hit.voxel = Eigen::Vector3i(i, j, -1);
    hit.face_axis = 2;
    const std::uint32_t c = world_.groundAt(i, j);
    if (occupied(c)) {
      hit.color = c;
    } else {
      // Earth beyond the world: half-metre patches of slightly different brightness.
      const double x = (px + g.minIndex().x()) * res, y = (py + g.minIndex().y()) * res;
      hit.color = shade(kOutsideGround, 0.92 + 0.16 * hashUnit(static_cast<int>(std::floor(x * 2)),
                                                               static_cast<int>(std::floor(y * 2)),
                                                               7, kJitterSeed));
    }
    return hit;
  }
  hit.kind = RayHit::Kind::kSky;
  hit.distance = std::numeric_limits<double>::infinity();
  return hit;
}

std::uint32_t Renderer::shadeHit(const RayHit& hit, const float dir[3]) const {
  if (hit.kind == RayHit::Kind::kNone) return rgb(0, 0, 0);
  if (hit.kind == RayHit::Kind::kSky) {
    const float up = std::clamp(dir[2], 0.0f, 1.0f);
    return mix(kSkyHorizon, kSkyZenith, std::sqrt(up));
  }
  float light = 1.0f;
  if (hit.kind == RayHit::Kind::kVoxel) {
    const int a = hit.face_axis;
    const bool positive_face = dir[a] < 0;  // the ray travels against the face's normal
    light = static_cast<float>(kFaceLight[2 * a + (positive_face ? 0 : 1)]);
  }
  if (options_.voxel_jitter > 0) {
    // One mix of the voxel's index: cheap, stable per voxel, uniform enough for texture.
    const std::uint64_t h = mix64(static_cast<std::uint64_t>(hit.voxel.x()) * 0x9E3779B1u ^
                                  static_cast<std::uint64_t>(hit.voxel.y()) * 0x85EBCA77u ^
                                  static_cast<std::uint64_t>(hit.voxel.z()) * 0xC2B2AE3Du);
    const float u = static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
    light *= 1.0f + static_cast<float>(options_.voxel_jitter) * (2.0f * u - 1.0f);
  }
  float f = 0.0f;  // haze fraction
  if (!fog_.empty()) {
    const float x = static_cast<float>(hit.distance) * fog_scale_;
    const int n = std::min(static_cast<int>(x), static_cast<int>(fog_.size()) - 2);
    const float w = std::min(1.0f, x - static_cast<float>(n));
    f = fog_[n] + (fog_[n + 1] - fog_[n]) * w;
  }
  const float keep = light * (1.0f - f);
  auto channel = [&](int c, int haze) {
    return static_cast<int>(static_cast<float>(c) * keep + static_cast<float>(haze) * f + 0.5f);
  };
  return rgb(channel(red(hit.color), red(kHaze)), channel(green(hit.color), green(kHaze)),
             channel(blue(hit.color), blue(kHaze)));
}

RayHit Renderer::castPixel(const Pose2& base, int u, int v) const {
  const Eigen::Isometry3d cam = cameraPose(base);
  return trace(cam.translation(), cam.linear() * pixelRay(u, v));
}

void Renderer::renderRows(const Eigen::Isometry3d& cam, double t_start, cv::Mat& img, int first,
                          int stride) const {
  const VoxelGrid& g = world_.solid();
  const double res = g.resolution();
  const Eigen::Matrix3f rot = cam.linear().cast<float>();
  const Eigen::Vector3d p = cam.translation();
  const float o[3] = {static_cast<float>(p.x() / res - g.minIndex().x()),
                      static_cast<float>(p.y() / res - g.minIndex().y()),
                      static_cast<float>(p.z() / res - g.minIndex().z())};
  const float height = static_cast<float>(p.z() / res);
  const float t0 = static_cast<float>(std::max(0.0, t_start / res - kStartBack));
  for (int v = first; v < height_; v += stride) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(v);
    const float* r = &rays_[static_cast<std::size_t>(v) * width_ * 3];
    for (int u = 0; u < width_; ++u, r += 3) {
      if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < 0.5f) {
        row[u] = cv::Vec3b(0, 0, 0);
        continue;
      }
      const float d[3] = {rot(0, 0) * r[0] + rot(0, 1) * r[1] + rot(0, 2) * r[2],
                          rot(1, 0) * r[0] + rot(1, 1) * r[1] + rot(1, 2) * r[2],
                          rot(2, 0) * r[0] + rot(2, 1) * r[1] + rot(2, 2) * r[2]};
      const std::uint32_t c = shadeHit(traceVoxels(o, height, d, t0), d);
      row[u] = cv::Vec3b(static_cast<uchar>(blue(c)), static_cast<uchar>(green(c)),
                         static_cast<uchar>(red(c)));
    }
  }
}

void Renderer::render(const Pose2& base, cv::Mat& out) const {
  const Eigen::Isometry3d cam = cameraPose(base);
  // Every ray leaves from the camera: none meets a voxel before the nearest one's distance.
  const double t_start = freeRadius(cam.translation());
  cv::Mat traced = options_.supersample == 1 ? out : cv::Mat();
  traced.create(height_, width_, CV_8UC3);
  const int n = std::min(options_.threads, height_);
  if (n <= 1) {
    renderRows(cam, t_start, traced, 0, 1);
  } else {
    std::vector<std::thread> helpers;
    helpers.reserve(n - 1);
    for (int k = 1; k < n; ++k)
      helpers.emplace_back(
          [this, &cam, t_start, &traced, k, n] { renderRows(cam, t_start, traced, k, n); });
    renderRows(cam, t_start, traced, 0, n);
    for (auto& t : helpers) t.join();
  }
  if (options_.supersample == 1) {
    out = traced;
  } else {
    cv::resize(traced, out, cv::Size(camera_.width, camera_.height), 0, 0, cv::INTER_AREA);
  }
}

cv::Mat Renderer::render(const Pose2& base) const {
  cv::Mat out;
  render(base, out);
  return out;
}

}  // namespace gnm::sim
