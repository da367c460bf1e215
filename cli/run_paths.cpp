// Paths read out of run logs, for the pictures (cli/run_paths.h).
#include "cli/run_paths.h"

namespace gnm::cli {

std::vector<Eigen::Vector2d> truePoints(const RunLogData& d) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& s : d.steps)
    if (s.true_pose) out.push_back(s.true_pose->translation());
  return out;
}

}  // namespace gnm::cli
