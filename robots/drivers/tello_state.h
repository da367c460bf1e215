#pragma once

#include <optional>
#include <string>

namespace gnm {

// One datagram of the Tello's state port (SDK 2.0), e.g.
// "mid:-1;x:0;y:0;z:0;mpry:0,0,0;pitch:0;roll:0;yaw:12;vgx:3;vgy:0;vgz:0;templ:60;temph:62;
//  tof:10;h:80;bat:87;baro:1.2;time:5;agx:0.00;agy:0.00;agz:-1000.00;\r\n".
// Angles in degrees (yaw clockwise positive), heights in cm, speeds in dm/s.
struct TelloState {
  int battery = -1;      // percent
  double yaw_deg = 0.0;  // clockwise positive, as the Tello reports it
  double vgx = 0.0;      // dm/s, forward
  double vgy = 0.0;      // dm/s, right
  double height_cm = 0.0;
  double flight_time_s = 0.0;

  // nullopt when the text has no `bat` and `yaw` fields (not a state string).
  static std::optional<TelloState> parse(const std::string& text);
};

}  // namespace gnm
