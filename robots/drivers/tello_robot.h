#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "robots/drivers/camera_source.h"
#include "robots/drivers/hardware_robot.h"
#include "robots/drivers/tello_state.h"
#include "robots/drivers/udp_socket.h"

namespace gnm {

// The `tello` driver: a DJI/Ryze Tello through its SDK 2.0, text over UDP.
//
//   driver:
//     type: tello
//     address: 192.168.10.1     the Tello (its own Wi-Fi access point)
//     command_port: 8889        where it takes commands; it answers to our sending port
//     state_port: 8890          where we listen for its state strings
//     video_port: 11111         where we listen for its H.264 stream (OpenCV's FFmpeg backend)
//     camera: ...               optional: another image source instead (see CameraSource)
//     takeoff: true             false: stay on the ground (a bench test: rc goes out, no flight)
//     response_timeout: 10      seconds to wait for `ok` (takeoff answers once airborne)
//     link_timeout: 1.5         seconds without a state string: the link is lost
//     rc_max: 100               the stick value (1..100) sent at max_v / max_w
//     min_battery: 15           percent: below it the Tello does not take off, or lands
//
// start(): `command` (SDK mode), `streamon`, the first image and state string, `takeoff`. Then
// `rc a b c d` at frame_rate from the held command: a = -vy, b = v, d = -w (the SDK's right,
// forward and clockwise are positive), each scaled so that the config's limit is rc_max; c = 0,
// the Tello holds its altitude. stop() sends `rc 0 0 0 0` (hover). A fault (no answer, lost
// link, low battery, no video) and the end of the run (destruction) land it.
//
// Odometry: the Tello measures no position, so gnm integrates the state port's speeds (vgx,
// vgy) and takes its yaw, relative to where it took off: an estimate that drifts.
class TelloRobot : public HardwareRobot {
 public:
  static constexpr double kStateSpeedToMetres = 0.1;  // state speeds are dm/s

  explicit TelloRobot(RobotConfig config);
  ~TelloRobot() override;

  void start() override;
  // The latest state string's battery percent, -1 before the first.
  int battery() const;
  // `rc` values for a command, as sent.
  std::string rcFor(const VelocityCommand& cmd) const;

 protected:
  void sendVelocity(const VelocityCommand& cmd) override;
  void sendStop() override;
  void onControlTick(const VelocityCommand& held, double now) override;
  void onFault(const std::string& reason) override;
  LatestFrame& frames() override { return camera_ ? camera_->frames() : no_frames_; }

 private:
  // Sends a command that the SDK answers and waits for the answer; RobotFault on `error` or
  // silence.
  void request(const std::string& command);
  void sendRc(const std::string& rc);
  void land();
  void stateLoop();

  std::string address_ = "192.168.10.1";
  std::uint16_t command_port_ = 8889;
  std::uint16_t state_port_ = 8890;
  std::uint16_t video_port_ = 11111;
  bool takeoff_ = true;
  double response_timeout_ = 10.0;
  double link_timeout_ = 1.5;
  int rc_max_ = 100;
  int min_battery_ = 15;
  CameraSourceSettings camera_settings_;

  std::unique_ptr<UdpSocket> command_socket_;
  std::unique_ptr<UdpSocket> state_socket_;
  std::unique_ptr<CameraSource> camera_;
  LatestFrame no_frames_;
  std::mutex command_mutex_;
  std::thread state_thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> flying_{false};
  std::atomic<bool> landed_{false};
  double last_rc_ = -1e9;

  mutable std::mutex state_mutex_;
  std::optional<TelloState> state_;
  double last_state_time_ = 0.0;
  double last_integration_time_ = 0.0;
  std::optional<double> yaw0_deg_;
  Pose2 pose_;
};

}  // namespace gnm
