#pragma once

#include <Eigen/Core>
#include <vector>

#include "policy/run_log.h"

namespace gnm::cli {

// The simulator's true positions of a run, in world frame (empty for a run on hardware).
std::vector<Eigen::Vector2d> truePoints(const RunLogData& d);

}  // namespace gnm::cli
