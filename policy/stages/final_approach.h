#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "policy/view_check.h"
#include "robots/controllers/waypoint_controller.h"

namespace gnm {

struct FinalApproachOptions {
  double max_metres = 0.6;   // m driven since the approach began
  int servo_matches = 12;    // fewer matches: nothing to servo on (the GNM approaches instead)
  int servo_consistent = 8;  // fewer consistent: the view's turn is noise
  double aligned = 10.0 * 3.14159265358979323846 / 180.0;  // rad
  std::size_t waypoints = 5;
};

// Stage "approach" of the navigator: near the goal by the map, not by the frame. A visual servo
// on the goal's image closes in: it turns in place until the view's turn is under `aligned`,
// then goes forward while the scene looks smaller than in the photo. Where too few matches agree to
// steer by, it turns by odometry to where the last view that did said the photo faces, or else to
// the heading the photo was taken at (measured against its node's when it was vouched). It gives up
// after max_metres, or when nothing is left to try; the robot then stops and says so.
class FinalApproach {
 public:
  using Options = FinalApproachOptions;
  explicit FinalApproach(Options options = {}) : options_(options) {}

  void reset() {
    start_.reset();
    view_heading_.reset();
  }
  bool started() const { return start_.has_value(); }
  // The approach begins (once): metres driven this run, odometry yaw, and the robot's heading
  // less the goal node's as the taught path estimates it (0 without one).
  void begin(double driven, double yaw, double heading_offset);

  struct Proposal {
    std::vector<NormalisedWaypoint> waypoints;  // empty: the GNM's waypoints approach
    bool give_up = false;
  };
  // `view`: the frame against the goal's image at the last arrival check; `photo_turn`: rad
  // from the goal node's heading to the photo's (nullopt: unknown).
  Proposal propose(double driven, double yaw, const std::optional<ViewComparison>& view,
                   std::optional<double> photo_turn);

 private:
  std::vector<NormalisedWaypoint> arc(double yaw, double reach) const;

  Options options_;
  std::optional<double> start_;  // metres driven this run when it began
  double start_yaw_ = 0;
  double heading_offset_ = 0;
  std::optional<double> view_heading_;  // odometry yaw that faces the photo, by the last view
};

}  // namespace gnm
