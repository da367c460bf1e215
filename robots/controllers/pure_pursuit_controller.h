#pragma once

#include "robots/controllers/waypoint_controller.h"

namespace gnm {

// Pure pursuit on the un-normalised waypoint: the arc from the robot through the target point
// (curvature k = 2 y / L^2), driven so that the arc's length is covered in the time the model
// meant ((index + 1) control periods), at most max_v. Ackermann bases keep |k| <=
// tan(max_steer) / wheelbase (a target inside the turning circle gets the tightest arc); every
// base keeps |w| = v |k| <= max_w by slowing down on the arc rather than leaving it. A target
// behind the robot (more than 90 degrees off the heading) is turned toward in place by bases
// that can (differential, holonomic); ackermann bases take the tightest forward arc toward it.
//
// The target is waypoint `waypoint_index`, or with `lookahead` > 0 the first waypoint from
// there on at least that far away (the last one if none is).
class PurePursuitController : public WaypointController {
 public:
  static constexpr double kEpsilon = 1e-6;  // metres: a target this close means "stay"

  PurePursuitController(int waypoint_index, double lookahead)
      : index_(waypoint_index), lookahead_(lookahead) {}
  VelocityCommand compute(const std::vector<NormalisedWaypoint>& waypoints,
                          const RobotConfig& robot) const override;
  std::string name() const override { return "pure_pursuit"; }

  // The largest curvature (1/m) a robot can drive: tan(max_steer) / wheelbase for ackermann,
  // infinity for the others.
  static double maxCurvature(const RobotConfig& robot);

 private:
  int index_;
  double lookahead_;
};

}  // namespace gnm
