#pragma once

#include <opencv2/core.hpp>

#include "robots/robot_config.h"

namespace gnm {

// An image as a driver received it (any size, 1, 3 or 4 channels, 8 or 16 bit) made into what
// every consumer expects: 8-bit BGR at the config's camera width x height. A different aspect
// ratio is centre-cropped first, so nothing is stretched. Done once, where the image arrives.
cv::Mat toCameraImage(const cv::Mat& raw, const CameraConfig& camera);

}  // namespace gnm
