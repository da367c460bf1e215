#pragma once

#include "robots/robot_config.h"
#include "robots/sim/degradations.h"

namespace gnm::test {

// The camera as the degradation suites move it (examples/eval/degradations*.yaml,
// camera_moved): 10 cm lower, pitched 10 degrees down, turned 5 degrees left.
inline CameraConfig movedCamera(const CameraConfig& camera) {
  sim::Degradations d;
  d.camera_height_delta = -0.1;
  d.camera_pitch_delta_deg = 10;
  d.camera_yaw_delta_deg = 5;
  return d.apply(camera);
}

}  // namespace gnm::test
