#pragma once

#include <memory>
#include <vector>

#include "dataset/branch_starts.h"
#include "policy/gnm_model.h"

namespace gnm::app {

// The GNM as the learner of a DAgger round (`gnm dataset collect --policy MODEL.yaml`): the
// waypoints its action head predicts toward the goal image, as the navigator's `policy` method
// drives by them. A non-finite answer is a ModelError (the collection stops, naming it).
class ModelLearner : public Learner {
 public:
  explicit ModelLearner(std::unique_ptr<GnmModel> model) : model_(std::move(model)) {}

  int contextLength() const override { return model_->contextLength(); }
  std::vector<NormalisedWaypoint> waypoints(const std::vector<cv::Mat>& context,
                                            const cv::Mat& goal) override {
    const GnmPrediction p = model_->predict(context, goal);
    std::vector<NormalisedWaypoint> out;
    out.reserve(p.waypoints.size());
    for (const Waypoint& w : p.waypoints) out.push_back({w.x, w.y, w.cos_yaw, w.sin_yaw});
    return out;
  }

 private:
  std::unique_ptr<GnmModel> model_;
};

}  // namespace gnm::app
