#include "robots/drivers/camera_image.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace gnm {

cv::Mat toCameraImage(const cv::Mat& raw, const CameraConfig& camera) {
  if (raw.empty()) throw std::runtime_error("empty camera image");
  cv::Mat eight = raw;
  if (raw.depth() == CV_16U) {
    raw.convertTo(eight, CV_8U, 1.0 / 257.0);
  } else if (raw.depth() != CV_8U) {
    cv::normalize(raw, eight, 0, 255, cv::NORM_MINMAX, CV_8U);
  }
  cv::Mat bgr;
  switch (eight.channels()) {
    case 1:
      cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      bgr = eight;
      break;
    case 4:
      cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      throw std::runtime_error("camera image with " + std::to_string(eight.channels()) +
                               " channels (expected 1, 3 or 4)");
  }
  const double want = static_cast<double>(camera.width) / camera.height;
  const double have = static_cast<double>(bgr.cols) / bgr.rows;
  cv::Rect roi(0, 0, bgr.cols, bgr.rows);
  if (have > want * 1.01) {
    roi.width = static_cast<int>(bgr.rows * want + 0.5);
    roi.x = (bgr.cols - roi.width) / 2;
  } else if (have < want / 1.01) {
    roi.height = static_cast<int>(bgr.cols / want + 0.5);
    roi.y = (bgr.rows - roi.height) / 2;
  }
  cv::Mat out;
  const cv::Mat cropped = bgr(roi);
  if (cropped.cols == camera.width && cropped.rows == camera.height) {
    out = cropped.clone();
  } else {
    const bool shrinking = cropped.cols > camera.width;
    cv::resize(cropped, out, cv::Size(camera.width, camera.height), 0, 0,
               shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  return out;
}

}  // namespace gnm
