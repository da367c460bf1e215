#pragma once
// Small hand-built worlds with known geometry for the simulator's tests.

#include <memory>

#include "robots/robot_config.h"
#include "robots/sim/world.h"
#include "robots/sim/world_builder.h"

namespace gnm::sim::test {

constexpr std::uint32_t kWallRed = rgb(255, 0, 0);
constexpr double kRes = 0.05;

// A world of [x0, x1) x [y0, y1) x [0, height) metres with one solid box in it.
inline World boxWorld(const Box& wall, std::uint32_t color = kWallRed, double x0 = -6,
                      double y0 = -6, double x1 = 6, double y1 = 6, double height = 2.0,
                      bool ground = false) {
  const int i0 = static_cast<int>(std::floor(x0 / kRes)),
            j0 = static_cast<int>(std::floor(y0 / kRes));
  const Eigen::Vector3i size(static_cast<int>(std::lround((x1 - x0) / kRes)),
                             static_cast<int>(std::lround((y1 - y0) / kRes)),
                             static_cast<int>(std::lround(height / kRes)));
  VoxelGrid g(kRes, Eigen::Vector3i(i0, j0, 0), size);
  auto first = [](double a) { return static_cast<int>(std::ceil(a / kRes - 0.5 - 1e-6)); };
  for (int k = first(wall.z0); k < first(wall.z1); ++k)
    for (int j = first(wall.y0); j < first(wall.y1); ++j)
      for (int i = first(wall.x0); i < first(wall.x1); ++i) g.set(i, j, k, color);
  std::vector<std::uint32_t> gr(static_cast<std::size_t>(size.x()) * size.y(),
                                ground ? rgb(90, 160, 60) : kEmpty);
  return World(std::move(g), std::move(gr), "test");
}

// A wall in the plane x = distance facing the origin, 0.2 m thick, `height` tall, 20 m wide.
inline World wallAhead(double distance, double height) {
  return boxWorld({distance, -10, 0, distance + 0.2, 10, height}, kWallRed, -12, -12, 12, 12,
                  height + 0.5);
}

inline RobotConfig testRobot(DriveType drive = DriveType::kDifferential) {
  RobotConfig r;
  r.name = "testbot";
  r.drive = drive;
  r.max_v = 0.5;
  r.max_w = 1.0;
  r.frame_rate = 4;
  r.max_acc = 1000;
  r.max_alpha = 1000;
  r.geometry.radius = 0.2;
  if (drive == DriveType::kAckermann) {
    r.geometry.wheelbase = 0.5;
    r.geometry.max_steer_deg = 30;
  }
  r.camera.width = 32;
  r.camera.height = 24;
  r.camera.fov_deg = 90;
  r.camera.mount_height = 0.5;
  r.driver.watchdog_timeout = 100;
  return r;
}

}  // namespace gnm::sim::test
