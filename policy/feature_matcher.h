#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <utility>
#include <vector>

#include "robots/robot_config.h"

namespace gnm {

// An image's ORB features: for each, its direction from the camera and its descriptor.
struct ImageFeatures {
  std::vector<double> azimuths;    // rad, + left of straight ahead, in the horizontal plane
  std::vector<double> elevations;  // rad, + above the horizon (the camera's pitch taken out)
  cv::Mat descriptors;           // one ORB descriptor a row
};

// ORB features for small robot frames and their ratio-tested matches. Frames are brought to the
// camera's configured size and upscaled before detection (160x120 holds too few ORB patches
// otherwise); the directions are those of the camera model at its own resolution.
class FeatureMatcher {
 public:
  explicit FeatureMatcher(const CameraConfig& camera);

  ImageFeatures detect(const cv::Mat& bgr) const;
  // (index in a, index in b) for each of a's features whose best match in b passes Lowe's
  // ratio test.
  std::vector<std::pair<int, int>> match(const ImageFeatures& a, const ImageFeatures& b) const;
  // The unit ray through a pixel (the camera's resolution, OpenCV's pixel-centre convention)
  // through the camera's model, in the level camera frame: x right, y down, z forward and
  // horizontal (the camera's configured pitch taken out).
  cv::Vec3d ray(const cv::Point2f& pixel) const;
  // The image in grey at the camera's configured size.
  cv::Mat grey(const cv::Mat& image) const;
  // rad a pixel spans at the image centre
  double pixelAngle() const { return 1.0 / focal_; }

 private:
  CameraConfig camera_;
  double focal_;
  double cos_pitch_, sin_pitch_;
  cv::Ptr<cv::ORB> orb_;
};

}  // namespace gnm
