#include "policy/stages/arrival_check.h"

#include <cstdio>

namespace gnm {

ArrivalCheck::ArrivalCheck(const FeatureMatcher& matcher, Options options)
    : views_(matcher, options.views), options_(options) {}

void ArrivalCheck::forgetGoal() {
  goal_features_.reset();
  last_view_.reset();
}

bool ArrivalCheck::check(const cv::Mat& frame, const cv::Mat& goal,
                         const std::function<double()>& model_distance, std::string& why) {
  if (!goal_features_) goal_features_ = views_.matcher().detect(goal);
  const ViewComparison view = views_.compare(views_.matcher().detect(frame), *goal_features_);
  last_view_ = view;
  if (view.same_place) {
    why = "the frame shows the goal's image: " + view.str();
    return true;
  }
  if (view.textured) {
    why = "the frame does not show the goal's image: " + view.str();
    return false;
  }
  const double d = model_distance();
  char text[160];
  std::snprintf(text, sizeof text,
                "too little texture to check the view (%s); the model puts the "
                "goal's image %.1f steps away",
                view.str().c_str(), d);
  why = text;
  return d < options_.goal_threshold;
}

}  // namespace gnm
