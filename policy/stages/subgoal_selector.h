#pragma once

#include <cstddef>
#include <functional>

namespace gnm {

struct SubgoalSelectorOptions {
  // The authors' close_threshold (model steps): a subgoal this near is passed for the next one.
  double close_threshold = 3.0;
  // Steer toward the node this many places after the estimate on the path: the estimate is
  // where the robot is, the next node where it goes. 0 is the authors' rule (the estimate
  // until it is predicted under close_threshold, then the next).
  int ahead = 1;
  // Pass the chosen subgoal too when the model says it is already under close_threshold (one
  // step further along the path than the authors go).
  bool advance_when_near = true;
};

// Stage "subgoal" of the navigator: which node of the planned path to steer toward, given the
// estimate's place on it and the model's distance to a candidate.
class SubgoalSelector {
 public:
  using Options = SubgoalSelectorOptions;
  explicit SubgoalSelector(Options options = {}) : options_(options) {}

  struct Choice {
    std::size_t index = 0;  // on the path
    double distance = 0;    // the model's steps to it (predict's answer)
  };
  // `estimate`: the estimate's index on a path of `path_size` nodes, `estimate_distance` the
  // model's steps to it; `predict(k)` asks the model for the steps to the path's node k (and
  // keeps its answer for the caller: the last call is the chosen node's).
  Choice select(std::size_t estimate, std::size_t path_size, double estimate_distance,
                const std::function<double(std::size_t)>& predict) const;

 private:
  Options options_;
};

}  // namespace gnm
