// The renderer against known geometry: a wall at a known distance fills exactly the rows the
// camera model says it must, for pinhole and fisheye cameras, tilted and turned.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "robots/sim/renderer.h"
#include "robots/sim/world_generator.h"
#include "tests/robots/sim_test_worlds.h"

namespace gnm::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The test's own statement of the camera model (robots/sim/renderer.h): the direction of
// output pixel (u, v)'s centre in the world, for a base at the origin facing +x.
Eigen::Vector3d expectedRay(const CameraConfig& c, int u, int v) {
  const double px = u + 0.5 - c.width / 2.0, py = v + 0.5 - c.height / 2.0;
  Eigen::Vector3d d;
  if (c.model == CameraModel::kPinhole) {
    const double f = (c.width / 2.0) / std::tan(c.fov_deg * kDeg / 2);
    d = Eigen::Vector3d(f, -px, -py).normalized();
  } else {
    const double f = (c.width / 2.0) / (c.fov_deg * kDeg / 2);
    const double r = std::hypot(px, py), th = r / f;
    d = Eigen::Vector3d(std::cos(th), -std::sin(th) * px / r, -std::sin(th) * py / r);
  }
  // Pitch down about the camera's left axis, then yaw about up.
  const double p = c.pitch_deg * kDeg, y = c.yaw_deg * kDeg;
  const Eigen::Vector3d pitched(std::cos(p) * d.x() + std::sin(p) * d.z(), d.y(),
                                -std::sin(p) * d.x() + std::cos(p) * d.z());
  return {std::cos(y) * pitched.x() - std::sin(y) * pitched.y(),
          std::sin(y) * pitched.x() + std::cos(y) * pitched.y(), pitched.z()};
}

// What a ray from height h must see with a wall of height H in the plane x = D, |y| < half_width,
// and nothing else: the wall, the ground in front of it, or the sky. `margin`
// (metres) marks rays passing within it of an edge, which the test does not judge.
enum class Sees { kWall, kGround, kSky, kEdge };
Sees expectedSight(const Eigen::Vector3d& d, double h, double D, double H, double half_width) {
  constexpr double margin = 1e-3;
  if (d.x() > 1e-9) {
    const double t = D / d.x(), z = h + t * d.z(), y = t * d.y();
    if (std::abs(z) < margin || std::abs(z - H) < margin ||
        std::abs(std::abs(y) - half_width) < margin)
      return Sees::kEdge;
    if (z > 0 && z < H && std::abs(y) < half_width) return Sees::kWall;
  }
  return d.z() < 0 ? Sees::kGround : Sees::kSky;
}

struct CameraCase {
  const char* name;
  CameraModel model;
  double fov, pitch, yaw;
  int width, height;
};

class WallRows : public ::testing::TestWithParam<CameraCase> {};

TEST_P(WallRows, EveryPixelSeesWhatTheModelSays) {
  const CameraCase& cc = GetParam();
  constexpr double kD = 2.0, kH = 1.0, kHeight = 0.5;
  const World w = test::wallAhead(kD, kH);
  CameraConfig c;
  c.model = cc.model;
  c.fov_deg = cc.fov;
  c.pitch_deg = cc.pitch;
  c.yaw_deg = cc.yaw;
  c.width = cc.width;
  c.height = cc.height;
  c.mount_height = kHeight;
  RenderOptions o;
  o.fog_distance = 0;
  o.voxel_jitter = 0;
  o.threads = 1;
  const Renderer r(w, c, o);
  const cv::Mat img = r.render(Pose2());
  ASSERT_EQ(img.cols, cc.width);
  ASSERT_EQ(img.rows, cc.height);
  int judged = 0, wall_rows_centre = 0;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d d = expectedRay(c, u, v);
      const Sees want = expectedSight(d, kHeight, kD, kH, 10.0);
      if (want == Sees::kEdge) continue;
      const RayHit hit = r.castPixel(Pose2(), u, v);
      const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
      const bool red = px[2] > 150 && px[1] < 40 && px[0] < 40;
      ++judged;
      if (want == Sees::kWall) {
        EXPECT_EQ(hit.kind, RayHit::Kind::kVoxel) << "pixel " << u << "," << v;
        EXPECT_TRUE(red) << "pixel " << u << "," << v;
        EXPECT_NEAR(hit.distance, kD / d.x(), 0.01);
        if (u == c.width / 2) ++wall_rows_centre;
      } else {
        EXPECT_EQ(hit.kind, want == Sees::kGround ? RayHit::Kind::kGround : RayHit::Kind::kSky)
            << "pixel " << u << "," << v;
        EXPECT_FALSE(red) << "pixel " << u << "," << v;
      }
    }
  EXPECT_GT(judged, c.width * c.height * 9 / 10);
  EXPECT_GT(wall_rows_centre, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Cameras, WallRows,
    ::testing::Values(CameraCase{"pinhole90", CameraModel::kPinhole, 90, 0, 0, 64, 48},
                      CameraCase{"pinhole60_pitched", CameraModel::kPinhole, 60, 15, 0, 48, 36},
                      CameraCase{"pinhole_turned", CameraModel::kPinhole, 90, -10, 20, 40, 30},
                      CameraCase{"fisheye120", CameraModel::kFisheye, 120, 0, 0, 64, 48},
                      CameraCase{"fisheye180_pitched", CameraModel::kFisheye, 180, 20, 0, 48, 36},
                      CameraCase{"fisheye200", CameraModel::kFisheye, 200, 0, 15, 64, 48}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Renderer, PinholeWallFillsExactlyTheRowsItMust) {
  // 64x48, 90 degrees: f = 32 px. From 0.5 m, a 1 m wall 2 m ahead spans z = 0.5 - (v - 23.5) / 16
  // in (0, 1): rows 16 to 31 exactly.
  const World w = test::wallAhead(2.0, 1.0);
  CameraConfig c;
  c.width = 64;
  c.height = 48;
  c.fov_deg = 90;
  c.mount_height = 0.5;
  RenderOptions o;
  o.fog_distance = 0;
  o.voxel_jitter = 0;
  const cv::Mat img = Renderer(w, c, o).render(Pose2());
  for (int v = 0; v < 48; ++v) {
    const cv::Vec3b px = img.at<cv::Vec3b>(v, 10);
    const bool red = px[2] > 150 && px[1] < 40 && px[0] < 40;
    EXPECT_EQ(red, v >= 16 && v <= 31) << "row " << v;
  }
  // Turned around, the camera sees no wall at all.
  const cv::Mat back = Renderer(w, c, o).render(Pose2(0, 0, std::numbers::pi));
  int red = 0;
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      red += back.at<cv::Vec3b>(v, u)[2] > 150 && back.at<cv::Vec3b>(v, u)[1] < 40;
  EXPECT_EQ(red, 0);
}

TEST(Renderer, WideFisheyeSeesBehindItself) {
  // A wall just behind: a pinhole sees none of it, a 200 degree fisheye sees it at both sides
  // (its edge pixels look 98 degrees off the axis).
  const World w = test::boxWorld({-0.5, -10, 0, -0.3, 10, 1.0});
  CameraConfig c;
  c.width = 64;
  c.height = 48;
  c.mount_height = 0.5;
  c.model = CameraModel::kFisheye;
  c.fov_deg = 200;
  const Renderer r(w, c);
  EXPECT_EQ(r.castPixel(Pose2(), 0, 24).kind, RayHit::Kind::kVoxel);
  EXPECT_EQ(r.castPixel(Pose2(), 63, 24).kind, RayHit::Kind::kVoxel);
  EXPECT_NE(r.castPixel(Pose2(), 32, 24).kind, RayHit::Kind::kVoxel);
  c.model = CameraModel::kPinhole;
  c.fov_deg = 120;
  const Renderer p(w, c);
  for (int u = 0; u < 64; ++u) EXPECT_NE(p.castPixel(Pose2(), u, 24).kind, RayHit::Kind::kVoxel);
}

TEST(Renderer, OffsetAndMountHeightPlaceTheCamera) {
  const World w = test::wallAhead(2.0, 1.0);
  CameraConfig c;
  c.mount_height = 0.7;
  c.offset = Eigen::Vector2d(0.5, 0.25);
  const Renderer r(w, c);
  const Eigen::Isometry3d cam = r.cameraPose(Pose2(1, 2, std::numbers::pi / 2));
  EXPECT_NEAR(cam.translation().x(), 1 - 0.25, 1e-12);
  EXPECT_NEAR(cam.translation().y(), 2 + 0.5, 1e-12);
  EXPECT_NEAR(cam.translation().z(), 0.7, 1e-12);
  // The optical axis points along the base's heading; the centre ray hits the wall at 1.5 m
  // when the camera sits 0.5 m forward.
  c.offset = Eigen::Vector2d(0.5, 0);
  c.width = 2;
  c.height = 2;
  const RayHit hit = Renderer(w, c).trace(Eigen::Vector3d(0.5, 0, 0.7), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(hit.kind, RayHit::Kind::kVoxel);
  EXPECT_NEAR(hit.distance, 1.5, 1e-4);
}

TEST(Renderer, FreeRadiusIsTheDistanceToTheNearestVoxel) {
  // Exact near voxels, a lower bound (within two bricks) far from them.
  const World w = test::wallAhead(2.0, 1.0);  // face at x = 2, top at z = 1
  const Renderer r(w, CameraConfig{});
  EXPECT_LE(r.freeRadius({0, 0, 0.5}), 2.0 + 1e-9);
  EXPECT_GE(r.freeRadius({0, 0, 0.5}), 2.0 - 2 * VoxelGrid::kBrick * test::kRes);
  EXPECT_NEAR(r.freeRadius({1.2, 3, 0.5}), 0.8, 1e-9);
  EXPECT_NEAR(r.freeRadius({1.5, 3, 0.5}), 0.5, 1e-9);
  EXPECT_NEAR(r.freeRadius({2.1, 0, 1.3}), 0.3, 1e-9) << "above the wall";
  EXPECT_NEAR(r.freeRadius({2.1, 0, 0.5}), 0.0, 1e-9) << "inside it";
}

TEST(Renderer, ThreadsAndRunsGiveIdenticalImages) {
  GeneratorOptions g;
  g.style = "office";
  g.width = 8;
  g.depth = 6;
  const World w = generateWorld(g);
  CameraConfig c;
  c.width = 40;
  c.height = 30;
  c.model = CameraModel::kFisheye;
  c.fov_deg = 170;
  RenderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Pose2 p(4, 3, 0.3);
  const cv::Mat a = Renderer(w, c, one).render(p), b = Renderer(w, c, two).render(p);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a, Renderer(w, c, one).render(p), cv::NORM_INF), 0.0);
  RenderOptions ss;
  ss.supersample = 2;
  const cv::Mat s = Renderer(w, c, ss).render(p);
  EXPECT_EQ(s.size(), a.size());
  EXPECT_LT(cv::norm(a, s, cv::NORM_L1) / a.total(), 60.0) << "supersampling smooths, same scene";
}

TEST(Renderer, RejectsCamerasItCannotDo) {
  const World w = test::wallAhead(2.0, 1.0);
  auto rejects = [&](CameraConfig c, const std::string& key) {
    try {
      Renderer(w, c, {}, "robot.yaml");
      ADD_FAILURE() << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("robot.yaml: camera." + key), std::string::npos)
          << e.what();
    }
  };
  CameraConfig c;
  c.width = 4096;
  rejects(c, "width");
  c = CameraConfig();
  c.height = 2000;
  rejects(c, "height");
  c = CameraConfig();
  c.fov_deg = 175;
  rejects(c, "fov_deg");
  c = CameraConfig();
  c.model = CameraModel::kFisheye;
  c.fov_deg = 230;
  rejects(c, "fov_deg");
  c = CameraConfig();
  c.mount_height = -0.1;
  rejects(c, "mount_height");
}

TEST(Renderer, SkyAboveGroundBelowAndHazeWithDistance) {
  // Nothing but the ground (with colour in the world, default earth beyond it).
  const World w = test::boxWorld({5, 5, 0, 5.2, 5.2, 0.2}, test::kWallRed, -3, -3, 3, 3, 1.0, true);
  CameraConfig c;
  c.width = 32;
  c.height = 24;
  const Renderer r(w, c);
  EXPECT_EQ(r.castPixel(Pose2(), 16, 2).kind, RayHit::Kind::kSky);
  const RayHit near = r.castPixel(Pose2(), 16, 22);
  EXPECT_EQ(near.kind, RayHit::Kind::kGround);
  EXPECT_EQ(near.color, rgb(90, 160, 60)) << "the world's ground colour";
  const RayHit far = r.castPixel(Pose2(), 16, 13);
  EXPECT_EQ(far.kind, RayHit::Kind::kGround);
  EXPECT_GT(far.distance, 3.0);
  EXPECT_NE(far.color, rgb(90, 160, 60)) << "outside the world: default earth";
}

}  // namespace
}  // namespace gnm::sim
