#include "policy/stages/subgoal_selector.h"

#include <algorithm>

namespace gnm {

SubgoalSelector::Choice SubgoalSelector::select(
    std::size_t estimate, std::size_t path_size, double estimate_distance,
    const std::function<double(std::size_t)>& predict) const {
  std::size_t target =
      std::min(estimate + static_cast<std::size_t>(std::max(0, options_.ahead)), path_size - 1);
  if (options_.ahead == 0 && estimate_distance < options_.close_threshold && target + 1 < path_size)
    ++target;
  double distance = predict(target);
  if (options_.advance_when_near && distance < options_.close_threshold && target + 1 < path_size) {
    ++target;
    distance = predict(target);
  }
  return {target, distance};
}

}  // namespace gnm
