#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace gnm {

// How a model's training code turned a camera frame into its input tensor. The runtime must do
// exactly the same, or the model sees images it was never trained on.
enum class ResizeMethod {
  // visualnav-transformer training: centre-crop to 4:3 (torchvision's rounding and padding),
  // then Pillow's bicubic resize (antialiased, fixed point), reproduced here bit for bit.
  kCrop43PillowBicubic,
  // drive-any-robot deployment: no crop; the [0, 1] float image is resized bilinearly
  // (align_corners=False, no antialias), as torchvision's tensor resize does.
  kTensorBilinear,
};

ResizeMethod parseResizeMethod(const std::string& name);  // throws InputError
std::string toString(ResizeMethod method);

struct PreprocessSpec {
  int width = 85;
  int height = 64;
  ResizeMethod method = ResizeMethod::kCrop43PillowBicubic;
  float mean[3] = {0.485f, 0.456f, 0.406f};  // RGB
  float std[3] = {0.229f, 0.224f, 0.225f};
};

// Turns 8-bit BGR frames into normalised RGB planes (3 x height x width, float32, CHW).
class ImagePreprocessor {
 public:
  explicit ImagePreprocessor(PreprocessSpec spec) : spec_(spec) {}

  const PreprocessSpec& spec() const { return spec_; }
  // The resized RGB image before normalisation (8-bit for the Pillow path, float [0,1] for the
  // tensor path); exposed for tests that compare against Python.
  cv::Mat resizedRgb(const cv::Mat& bgr) const;
  // Writes 3 * height * width floats, channel-major, to `out`.
  void toPlanes(const cv::Mat& bgr, float* out) const;

  // torchvision.transforms.functional.center_crop to the 4:3 aspect the GNM trains on.
  static cv::Mat centerCrop43(const cv::Mat& rgb);
  // Pillow's Image.resize(size, BICUBIC) for 8-bit RGB images, bit for bit.
  static cv::Mat pillowBicubicResize(const cv::Mat& rgb, int width, int height);

 private:
  PreprocessSpec spec_;
};

}  // namespace gnm
