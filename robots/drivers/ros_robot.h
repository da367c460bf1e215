#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "robots/drivers/camera_source.h"
#include "robots/drivers/hardware_robot.h"

namespace gnm {

// The `ros` driver (ROS 1, built when roscpp is found): geometry_msgs/Twist out,
// sensor_msgs/Image and nav_msgs/Odometry in.
//
//   driver:
//     type: ros
//     master_uri: http://localhost:11311   default: $ROS_MASTER_URI, else this
//     node_name: gnm
//     cmd_vel_topic: /cmd_vel              Twist: linear.x = v, linear.y = vy, angular.z = w;
//                                          the held command is republished at frame_rate
//     image_topic: /camera/image_raw       any encoding: colour and Bayer through cv_bridge to
//                                          BGR; 16-bit and float images scaled to 8 bits
//     odom_topic: /odom                    pose x, y and the yaw of its quaternion
//     camera: ...                          optional: a CameraSource instead of image_topic
//     startup_timeout: 5                   seconds to wait for the master and the first image
//
// A master that goes away is a fault: the robot is stopped (a zero Twist is published while
// the connection to the base still stands) and the run ends.
class RosRobot : public HardwareRobot {
 public:
  static constexpr double kMasterCheckPeriod = 1.0;  // seconds between checks of the master

  explicit RosRobot(RobotConfig config);
  ~RosRobot() override;

  void start() override;

 protected:
  void sendVelocity(const VelocityCommand& cmd) override;
  void sendStop() override;
  void onControlTick(const VelocityCommand& held, double now) override;
  LatestFrame& frames() override { return camera_ ? camera_->frames() : topic_frames_; }

 private:
  struct Ros;  // the roscpp objects, kept out of this header
  void monitorMaster();

  std::string master_uri_;
  std::string node_name_ = "gnm";
  std::string cmd_vel_topic_ = "/cmd_vel";
  std::string image_topic_ = "/camera/image_raw";
  std::string odom_topic_ = "/odom";
  double startup_timeout_ = 5.0;
  std::optional<CameraSourceSettings> camera_settings_;
  std::unique_ptr<CameraSource> camera_;
  LatestFrame topic_frames_;
  std::unique_ptr<Ros> ros_;
  std::atomic<bool> running_{false};
  std::thread monitor_;
  double last_publish_ = -1e9;
};

}  // namespace gnm
