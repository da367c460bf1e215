#include "robots/drivers/ros_robot.h"

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <cmath>
#include <cstdlib>
#include <mutex>

#include "robots/drivers/camera_image.h"

namespace gnm {
namespace {

constexpr double kPollSeconds = 0.05;
constexpr double kRepublishFraction = 0.9;  // republish a little before each frame period ends
constexpr int kQueueSize = 1;               // only the newest image or pose matters

// roscpp allows one initialisation per process, with one master.
std::mutex g_init_mutex;
std::string g_initialised_master;

void initRos(const std::string& master_uri, const std::string& node_name) {
  std::lock_guard lock(g_init_mutex);
  if (!g_initialised_master.empty()) {
    if (g_initialised_master != master_uri)
      throw InputError("driver.master_uri: this process already talks to the ROS master at " +
                       g_initialised_master + "; one master per process");
    return;
  }
  ros::M_string remappings{{"__master", master_uri}};
  ros::init(remappings, node_name,
            ros::init_options::NoSigintHandler | ros::init_options::AnonymousName |
                ros::init_options::NoRosout);
  g_initialised_master = master_uri;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

}  // namespace

struct RosRobot::Ros {
  std::unique_ptr<ros::NodeHandle> node;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Publisher cmd_vel;
  ros::Subscriber image;
  ros::Subscriber odom;
  std::mutex publish_mutex;
};

RosRobot::RosRobot(RobotConfig config) : HardwareRobot(std::move(config)) {
  const ConfigNode s = settings();
  const char* env = std::getenv("ROS_MASTER_URI");
  master_uri_ = s.stringOr("master_uri", env && *env ? env : "http://localhost:11311");
  if (master_uri_.rfind("http://", 0) != 0)
    s.fail("master_uri", "a master URI like http://localhost:11311, got '" + master_uri_ + "'");
  node_name_ = s.stringOr("node_name", node_name_);
  cmd_vel_topic_ = s.stringOr("cmd_vel_topic", cmd_vel_topic_);
  image_topic_ = s.stringOr("image_topic", image_topic_);
  odom_topic_ = s.stringOr("odom_topic", odom_topic_);
  startup_timeout_ = s.numberOr("startup_timeout", startup_timeout_, NumberRange::positive());
  if (s.has("camera")) camera_settings_ = CameraSourceSettings::fromDriver(s, config_.file);
}

RosRobot::~RosRobot() {
  shutdown();
  running_ = false;
  if (monitor_.joinable()) monitor_.join();
  if (ros_) {
    ros_->spinner->stop();
    ros_->image.shutdown();
    ros_->odom.shutdown();
    ros_->cmd_vel.shutdown();
  }
  camera_.reset();
}

void RosRobot::start() {
  if (ros_) return;
  initRos(master_uri_, node_name_);
  const double deadline = clock_.now() + startup_timeout_;
  while (!ros::master::check()) {
    if (clock_.now() > deadline)
      throw RobotFault(config_.name + ": no ROS master at " + master_uri_ + " within " +
                       std::to_string(startup_timeout_).substr(0, 4) + " s");
    clock_.sleepUntil(clock_.now() + kPollSeconds * 4);
  }
  ros_ = std::make_unique<Ros>();
  ros_->node = std::make_unique<ros::NodeHandle>();
  ros_->cmd_vel = ros_->node->advertise<geometry_msgs::Twist>(cmd_vel_topic_, kQueueSize);
  ros_->odom = ros_->node->subscribe<nav_msgs::Odometry>(
      odom_topic_, kQueueSize, [this](const nav_msgs::Odometry::ConstPtr& m) {
        const auto& p = m->pose.pose;
        setOdometry(Pose2(p.position.x, p.position.y, yawOf(p.orientation)));
      });
  if (!camera_settings_) {
    ros_->image = ros_->node->subscribe<sensor_msgs::Image>(
        image_topic_, kQueueSize, [this](const sensor_msgs::Image::ConstPtr& m) {
          const double stamp = clock_.now();
          try {
            cv_bridge::CvImageConstPtr cv;
            try {
              cv = cv_bridge::toCvShare(m, "bgr8");  // colour, mono, Bayer, YUV422
            } catch (const cv_bridge::Exception&) {
              cv = cv_bridge::toCvShare(m);  // depth-like (16-bit, float): scaled below
            }
            topic_frames_.publish(toCameraImage(cv->image, config_.camera), stamp);
          } catch (const std::exception& e) {
            fault("image on " + image_topic_ + " (encoding '" + m->encoding + "'): " + e.what());
          }
        });
  }
  ros_->spinner = std::make_unique<ros::AsyncSpinner>(1);
  ros_->spinner->start();
  if (camera_settings_) {
    camera_ = startCamera(*camera_settings_);
  } else if (!topic_frames_.waitNewer(0, deadline)) {
    fault("no image on " + image_topic_ + " within " +
          std::to_string(startup_timeout_).substr(0, 4) + " s");
    throw RobotFault(*faultReason());
  }
  running_ = true;
  monitor_ = std::thread([this] { monitorMaster(); });
  startControl();
}

void RosRobot::monitorMaster() {
  double next = clock_.now() + kMasterCheckPeriod;
  while (running_) {
    clock_.sleepUntil(std::min(next, clock_.now() + kPollSeconds));
    if (clock_.now() < next) continue;
    next += kMasterCheckPeriod;
    if (!ros::master::check()) {
      fault("the ROS master at " + master_uri_ + " went away");
      return;
    }
  }
}

void RosRobot::sendVelocity(const VelocityCommand& cmd) {
  if (!ros_) return;
  geometry_msgs::Twist t;
  t.linear.x = cmd.v;
  t.linear.y = cmd.vy;
  t.angular.z = cmd.w;
  std::lock_guard lock(ros_->publish_mutex);
  ros_->cmd_vel.publish(t);
  last_publish_ = clock_.now();
}

void RosRobot::sendStop() {
  try {
    sendVelocity(VelocityCommand::zero());
  } catch (const std::exception&) {
  }
}

void RosRobot::onControlTick(const VelocityCommand& held, double now) {
  double last;
  {
    std::lock_guard lock(ros_->publish_mutex);
    last = last_publish_;
  }
  if (now - last >= kRepublishFraction / config_.frame_rate) sendVelocity(held);
}

}  // namespace gnm
