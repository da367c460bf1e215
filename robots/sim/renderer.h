#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robots/robot_config.h"
#include "robots/sim/world.h"

namespace gnm::sim {

struct RenderOptions {
  int threads = 2;             // rows are shared among this many threads (1 = the caller only)
  int supersample = 1;         // rays per pixel side; >1 renders larger and area-averages
  double max_range = 60.0;     // metres; beyond it a ray sees the sky
  double fog_distance = 30.0;  // metres over which colours fade 63% toward the haze; 0 = off
  double voxel_jitter = 0.06;  // per-voxel brightness variation (fine texture); 0 = off
};

// What a pixel's ray met.
struct RayHit {
  enum class Kind { kVoxel, kGround, kSky, kNone };
  Kind kind = Kind::kNone;  // kNone: no ray (a fisheye pixel past 180 degrees off axis)
  double distance = 0;      // metres along the ray (infinity for the sky)
  Eigen::Vector3i voxel = Eigen::Vector3i::Zero();  // the voxel hit (kVoxel), or the ground cell
  int face_axis = 2;        // axis of the face that was entered (0 x, 1 y, 2 z)
  std::uint32_t color = 0;  // the surface's packed colour before shading
};

// The camera image of a world from a robot's pose, one ray per pixel (or supersample^2), traced
// through the world's brick grid with a two-level Amanatides-Woo DDA: empty 8^3 bricks are
// crossed in one step, occupied ones voxel by voxel. The ground plane z = 0 carries the world's
// ground colours (default earth outside the world); the sky is a gradient. Shading: a fixed
// light per face direction, haze with distance, a little per-voxel jitter.
//
// Cameras (robots/robot_config.h): pinhole (rectilinear, horizontal fov) or fisheye (equidistant
// r = f * theta, f = (width / 2) / (fov / 2), up to 200 degrees horizontally; the image is full
// frame, pixels more than 180 degrees off axis are black). The camera sits at `offset` on the
// base, `mount_height` above the ground, turned by `yaw_deg` (left positive) and tilted by
// `pitch_deg` (down positive). Camera frame: x forward, y left, z up; image u right, v down.
class Renderer {
 public:
  static constexpr int kMaxSide = 1024;  // pixels per side the simulator renders

  // Throws InputError if the camera is one the renderer can't do; `where` names it in the message
  // (e.g. "robot.yaml"). The world must outlive the renderer (it is read, not copied).
  Renderer(const World& world, const CameraConfig& camera, RenderOptions options = {},
           const std::string& where = "camera");
  static void checkSupported(const CameraConfig& camera, const std::string& where);

  const CameraConfig& camera() const { return camera_; }
  const RenderOptions& options() const { return options_; }

  // The image (8-bit BGR, camera width x height) seen from a base pose.
  cv::Mat render(const Pose2& base) const;
  void render(const Pose2& base, cv::Mat& out) const;

  // The camera's position and orientation (world from camera) for a base pose.
  Eigen::Isometry3d cameraPose(const Pose2& base) const;
  // The unit ray of pixel (u, v) in the camera frame at the output resolution (zero if none).
  Eigen::Vector3d pixelRay(double u, double v) const;
  // Traces one ray from a world point along a world direction (unit).
  RayHit trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  // Metres from a point to the nearest solid voxel (at most max_range).
  double freeRadius(const Eigen::Vector3d& point) const;
  // What the centre ray of output pixel (u, v) meets from a base pose.
  RayHit castPixel(const Pose2& base, int u, int v) const;

 private:
  void buildSkip();
  // As trace(), skipping the first t_start metres (which must hold no solid voxel).
  RayHit trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
               double t_start) const;
  void renderRows(const Eigen::Isometry3d& cam, double t_start, cv::Mat& img, int first,
                  int stride) const;
  // A ray in grid-local voxel units from o (height: above the ground, in voxels), from t0.
  RayHit traceVoxels(const float o[3], float height, const float d[3], float t0) const;
  std::uint32_t shadeHit(const RayHit& hit, const float dir[3]) const;

  const World& world_;
  CameraConfig camera_;
  RenderOptions options_;
  int width_, height_;       // traced resolution (output x supersample)
  std::vector<float> rays_;  // camera-frame unit rays, 3 floats a traced pixel (0,0,0: none)
  // The brick table with empty bricks as -(Chebyshev distance to the nearest occupied brick).
  std::vector<std::int32_t> cells_;
  std::vector<float> fog_;  // haze fraction by distance (empty: no haze)
  float fog_scale_ = 0;     // table entries per metre
};

}  // namespace gnm::sim
