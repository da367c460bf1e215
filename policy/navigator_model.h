#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "mapping/distance_model.h"
#include "policy/gnm_model.h"

namespace gnm {

// What the navigator needs from a navigation model: the map's distances (DistanceModel, for
// localisation) plus distance and waypoints toward one goal image. GnmModel provides both through
// GnmNavigatorModel; unit tests use a double.
class NavigatorModel : public DistanceModel {
 public:
  // Throws (ModelError or anything else) when the model cannot answer; the navigator's caller
  // stops the robot.
  virtual GnmPrediction predict(const std::vector<cv::Mat>& context, const cv::Mat& goal) = 0;
};

// The GNM runtime as a NavigatorModel. A navigation step asks about the same context twice
// (localisation, then waypoints), so the observation encoding of the last context is kept and
// reused while the context holds the same images.
class GnmNavigatorModel : public NavigatorModel {
 public:
  explicit GnmNavigatorModel(GnmModel& model) : model_(model) {}

  int contextLength() const override { return model_.contextLength(); }
  std::vector<float> distances(const std::vector<cv::Mat>& context,
                               const std::vector<cv::Mat>& goals) override;
  std::vector<float> embedding(const std::vector<cv::Mat>& context) override;
  std::string name() const override { return model_.name(); }
  GnmPrediction predict(const std::vector<cv::Mat>& context, const cv::Mat& goal) override;

  GnmModel& model() { return model_; }
  std::size_t encoderRuns() const { return encoder_runs_; }

 private:
  void encode(const std::vector<cv::Mat>& context);

  GnmModel& model_;
  std::vector<cv::Mat> cached_context_;  // holds the images, so their buffers stay unique
  cv::Mat obs_blob_, obs_encoding_;
  std::size_t encoder_runs_ = 0;
};

}  // namespace gnm
