// FeatureMatcher's camera geometry: the rays and azimuths of known pixels, level and pitched.
#include "policy/feature_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace gnm {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(FeatureMatcher, RaysThroughKnownPixels) {
  CameraConfig cam;  // 160x120 pinhole, 90 deg
  const FeatureMatcher level(cam);
  // The right edge of the image (pixel 159's far side) is 45 deg to the right.
  const cv::Vec3d edge = level.ray({159.5f, 59.5f});
  EXPECT_NEAR(std::atan2(edge[0], edge[2]), 45 * kDeg, 1e-9);
  EXPECT_NEAR(edge[1], 0.0, 1e-9);
  EXPECT_NEAR(level.pixelAngle(), 1.0 / 80.0, 1e-12);

  // Pitched down 30 deg: the optical centre looks 30 deg below the horizon, straight ahead.
  cam.pitch_deg = 30;
  const FeatureMatcher pitched(cam);
  const cv::Vec3d centre = pitched.ray({79.5f, 59.5f});
  EXPECT_NEAR(centre[0], 0.0, 1e-9);
  EXPECT_NEAR(std::atan2(centre[1], centre[2]), 30 * kDeg, 1e-9);

  // Fisheye (equidistant): the radius in pixels is proportional to the angle off the axis.
  cam = CameraConfig{};
  cam.model = CameraModel::kFisheye;
  cam.fov_deg = 180;
  const FeatureMatcher fisheye(cam);
  const cv::Vec3d side = fisheye.ray({159.5f, 59.5f});
  EXPECT_NEAR(std::atan2(side[0], side[2]), 90 * kDeg, 1e-9);
}

TEST(FeatureMatcher, AnImageMatchesItselfFeatureForFeature) {
  const CameraConfig cam;
  const FeatureMatcher matcher(cam);
  cv::Mat image(120, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::RNG rng(3);
  for (int k = 0; k < 60; ++k)
    cv::rectangle(
        image,
        cv::Rect(rng.uniform(0, 150), rng.uniform(0, 110), rng.uniform(4, 20), rng.uniform(4, 20)),
        cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), -1);
  const ImageFeatures f = matcher.detect(image);
  ASSERT_GT(f.azimuths.size(), 20u);
  const auto matches = matcher.match(f, f);
  EXPECT_GT(matches.size(), f.azimuths.size() / 2);
  for (const auto& [a, b] : matches) EXPECT_NEAR(f.azimuths[a], f.azimuths[b], 1e-9);
}

}  // namespace
}  // namespace gnm
