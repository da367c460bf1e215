#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "policy/view_check.h"

namespace gnm {

struct ArrivalCheckOptions {
  // A photo is placed at the node whose view it shares but reached only where it was taken:
  // log scale 0.15, about 0.5 m of scenery 3 m away.
  ViewCheckOptions views = tightened({});
  double goal_threshold = 3.0;  // model steps, for views too bare to judge
  static ViewCheckOptions tightened(ViewCheckOptions o) {
    o.max_log_scale = 0.15;
    return o;
  }
};

// Stage "arrival" of the navigator: "reached" needs evidence from the current frame against the
// goal's image (the photo, or the goal node's image). The same view by ViewCheck at a tight
// scale; or, where either image has too little texture to judge, the model's distance from the
// current context under goal_threshold. Dead reckoning and the localiser's "at the goal node"
// only start the final approach; they never end a run as reached.
class ArrivalCheck {
 public:
  using Options = ArrivalCheckOptions;
  ArrivalCheck(const FeatureMatcher& matcher, Options options);

  // A new goal image: its features are detected again at the next check.
  void forgetGoal();
  // Whether `frame` shows `goal`; `why` says what was seen. `model_distance` is asked only when
  // the views are too bare to judge.
  bool check(const cv::Mat& frame, const cv::Mat& goal,
             const std::function<double()>& model_distance, std::string& why);
  // The current frame against the goal's image at the last check (the final approach steers by
  // it), nullopt before the first.
  const std::optional<ViewComparison>& lastView() const { return last_view_; }

 private:
  ViewCheck views_;
  Options options_;
  std::optional<ImageFeatures> goal_features_;
  std::optional<ViewComparison> last_view_;
};

}  // namespace gnm
