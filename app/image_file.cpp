#include "app/image_file.h"

#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace gnm::app {

void writeImageFile(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw InputError("cannot write image '" + path + "': " + e.what());
  }
  if (!ok)
    throw InputError("cannot write image '" + path +
                     "' (is the folder there, and is the extension .png or .jpg?)");
}

}  // namespace gnm::app
