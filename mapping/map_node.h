#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"

namespace gnm {

using NodeId = std::int64_t;

// One observation of a topological map: the captured frame (a PNG in the map's images/ folder),
// where odometry said the robot was (absent for maps imported from the authors' bare topomap
// folders), when it was captured (seconds on the robot's clock), which traversal recorded it,
// and an optional unique name and free tags given by people.
struct MapNode {
  NodeId id = 0;
  std::string image;  // path relative to the map directory, e.g. "images/000042.png"
  std::optional<Pose2> odometry;
  double time = 0.0;
  int traversal = 0;
  std::string name;  // empty when unnamed; unique within a map otherwise
  std::vector<std::string> tags;

  bool hasTag(const std::string& tag) const;
};

}  // namespace gnm
