#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <thread>

#include "core/config_node.h"
#include "robots/drivers/latest_frame.h"
#include "robots/robot_config.h"

namespace gnm {

// Where a driver's images come from, read from the driver section's `camera` key: either the
// source alone (`camera: /dev/video0`) or a mapping:
//   camera:
//     source: clip.mp4      a V4L2 device (0, /dev/video0), a video file (relative to the robot
//                           file's folder), a URL (rtsp://, udp://, http://) or a GStreamer
//                           pipeline (anything with a '!')
//     replay_rate: 10       files only: frames per second to replay at (default: the file's own)
//     loop: false           files only: start again at the end instead of ending the run
//     open_timeout: 10      seconds to wait for the first image
struct CameraSourceSettings {
  enum class Kind { kDevice, kFile, kUrl, kGstreamer };
  Kind kind = Kind::kDevice;
  std::string source;  // as resolved: a device index or path, an absolute file path, a URL
  int device_index = -1;
  double replay_rate = 0.0;
  bool loop = false;
  double open_timeout = 10.0;

  // Reads driver.camera of `driver`; ConfigError (file:line) for a missing file or device, or a
  // backend this OpenCV lacks.
  static CameraSourceSettings fromDriver(const ConfigNode& driver, const std::string& robot_file);
  // A source given directly (a driver's own default, e.g. the Tello's UDP stream).
  static CameraSourceSettings url(const std::string& url, double open_timeout);
  std::string describe() const;
};

// Images from OpenCV's VideoCapture. A thread grabs continuously and keeps only the newest image
// (converted to the config's camera size once), stamped on arrival with the steady clock, so a
// slow consumer never reads a stale frame out of a driver buffer. A device or stream that stops
// delivering, or a file that ends, closes the mailbox with the reason.
class CameraSource {
 public:
  static constexpr double kReadFailureLimit = 2.0;  // seconds of failed reads: the camera is gone

  CameraSource(CameraSourceSettings settings, CameraConfig camera);
  ~CameraSource();
  CameraSource(const CameraSource&) = delete;
  CameraSource& operator=(const CameraSource&) = delete;

  // Opens the source and waits for the first image; RobotFault naming the source if none
  // comes within open_timeout.
  void start();
  LatestFrame& frames() { return frames_; }
  const CameraSourceSettings& settings() const { return settings_; }

 private:
  void grabLoop();

  CameraSourceSettings settings_;
  CameraConfig camera_;
  LatestFrame frames_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace gnm
