#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace gnm {

// What the map needs from a navigation model: the predicted temporal distance (in steps of the
// model's training spacing) from an observation context to each of a batch of goal images. The
// distance is not symmetric. mapping/ knows models only through this interface; policy/'s GNM
// runtime implements it.
class DistanceModel {
 public:
  virtual ~DistanceModel() = default;

  // How many frames a context holds (the model's context_size + 1), oldest first.
  virtual int contextLength() const = 0;
  // One distance per goal, in order; `context` has contextLength() BGR images (oldest first,
  // the observation last), `goals` any number. Distances are the model's regression output and
  // may be slightly negative; the map clamps them to 0 where it stores them.
  virtual std::vector<float> distances(const std::vector<cv::Mat>& context,
                                       const std::vector<cv::Mat>& goals) = 0;
  // A compact description of an observation context (the same contextLength() images as for
  // distances()) for cheap candidate search by cosine similarity; every call returns the same
  // length. An empty vector means the model has none: the linker then proposes odometry
  // neighbours only and relocalisation scores every node.
  virtual std::vector<float> embedding(const std::vector<cv::Mat>& context) = 0;
  // Identifies the model in the map's edge records.
  virtual std::string name() const = 0;
};

}  // namespace gnm
