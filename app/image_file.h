#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace gnm::app {

// Writes a picture (a map drawing, a rendered frame, a run) where the user asked, as the
// extension says (.png, .jpg). InputError naming the path when it cannot be written.
void writeImageFile(const std::string& path, const cv::Mat& image);

}  // namespace gnm::app
