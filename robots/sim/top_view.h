#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "core/pose.h"
#include "robots/sim/world.h"

namespace gnm::sim {

// A top-down picture of a world, as a floor plan: each column shows its highest voxel below
// `cut_height` (so ceilings and tree crowns don't hide the floor), shaded by height, else its
// ground colour. North (+y) is up.
class TopView {
 public:
  static constexpr int kMaxSide = 4000;     // pixels
  static constexpr int kDefaultSide = 800;  // pixels on the longer side, at least, by default

  struct Options {
    double cut_height = 2.0;      // metres
    double pixels_per_metre = 0;  // 0: one pixel per voxel column, or more to make kDefaultSide
  };

  TopView(const World& world, const Options& options);
  TopView(const World& world) : TopView(world, Options{}) {}

  const cv::Mat& image() const { return image_; }
  cv::Point2f toPixel(double x, double y) const;
  void drawPath(const std::vector<Eigen::Vector2d>& points, const cv::Scalar& bgr,
                int thickness = 2);
  void drawPose(const Pose2& pose, double radius, const cv::Scalar& bgr);

 private:
  WorldBounds bounds_;
  double scale_;  // pixels per metre
  cv::Mat image_;
};

}  // namespace gnm::sim
