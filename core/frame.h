#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "core/pose.h"

namespace gnm {

// One camera observation as every consumer sees it: the image (8-bit BGR, as OpenCV delivers
// it), the time it was captured (seconds on the robot's clock) and the wheel/visual odometry pose
// at that time. Never ground truth.
struct Frame {
  cv::Mat image;
  double stamp = 0.0;
  Pose2 odometry;
  std::uint64_t sequence = 0;
};

}  // namespace gnm
