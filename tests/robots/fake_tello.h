#pragma once

#include <atomic>
#include <mutex>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>
#include <vector>

#include "robots/drivers/udp_socket.h"
#include "tests/robots/driver_test_support.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {

// A Tello on loopback for the tests: answers `ok` to the SDK's commands as the SDK 2.0 documents
// (nothing to `rc`), sends state strings to the driver's state port at 20 Hz, and records what it
// was sent. Can be told to stay silent, to stop sending state (a lost link) or to run low.
class FakeTello {
 public:
  struct Options {
    bool answer = true;
    int battery = 87;
    double yaw_deg = 30.0;
    int vgx = 0;  // dm/s
  };

  explicit FakeTello(Options options) : options_(options), socket_("127.0.0.1", 0) {
    // A free port for the driver's state socket: taken and let go.
    { state_port_ = gnm::UdpSocket("127.0.0.1", 0).localPort(); }
    thread_ = std::thread([this] { run(); });
  }
  FakeTello() : FakeTello(Options{}) {}
  ~FakeTello() {
    running_ = false;
    thread_.join();
  }

  std::uint16_t commandPort() const { return socket_.localPort(); }
  std::uint16_t statePort() const { return state_port_; }
  void stopState() { send_state_ = false; }

  std::vector<std::string> received() const {
    std::lock_guard lock(mutex_);
    return received_;
  }
  std::string lastRc() const {
    std::lock_guard lock(mutex_);
    for (auto it = received_.rbegin(); it != received_.rend(); ++it)
      if (it->rfind("rc ", 0) == 0) return *it;
    return "";
  }
  // The commands other than rc, in order.
  std::vector<std::string> sdkCommands() const {
    std::vector<std::string> out;
    for (const auto& c : received())
      if (c.rfind("rc ", 0) != 0) out.push_back(c);
    return out;
  }

 private:
  void run() {
    auto next_state = std::chrono::steady_clock::now();
    while (running_) {
      if (auto d = socket_.receive(0.01)) {
        {
          std::lock_guard lock(mutex_);
          received_.push_back(d->text);
        }
        if (options_.answer && d->text.rfind("rc ", 0) != 0) socket_.sendTo(d->host, d->port, "ok");
      }
      if (send_state_ && options_.answer && std::chrono::steady_clock::now() >= next_state) {
        next_state += std::chrono::milliseconds(50);
        const std::string state =
            "mid:-1;x:0;y:0;z:0;mpry:0,0,0;pitch:0;roll:0;yaw:" +
            std::to_string(static_cast<int>(options_.yaw_deg)) +
            ";vgx:" + std::to_string(options_.vgx) +
            ";vgy:0;vgz:0;templ:60;temph:62;tof:85;h:80;bat:" + std::to_string(options_.battery) +
            ";baro:12.5;time:3;agx:0.00;agy:0.00;agz:-1000.00;\r\n";
        socket_.sendTo("127.0.0.1", state_port_, state);
      }
    }
  }

  Options options_;
  gnm::UdpSocket socket_;
  std::uint16_t state_port_ = 0;
  std::atomic<bool> running_{true};
  std::atomic<bool> send_state_{true};
  mutable std::mutex mutex_;
  std::vector<std::string> received_;
  std::thread thread_;
};

// The Tello's video is H.264 over UDP; these tests give the driver a video file as its camera
// (driver.camera) so that they need no encoder; the SDK conversation is the real one.
inline std::string videoFile() {
  static const std::string path = [] {
    const auto dir = tempDir("tello_video");
    const std::string p = (dir / "tello.avi").string();
    cv::VideoWriter w(p, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                      cv::Size(96, 72));
    for (int i = 0; i < 30; ++i) w.write(cv::Mat(72, 96, CV_8UC3, cv::Scalar(40, 90, 160)));
    return p;
  }();
  return path;
}

inline std::string telloDriver(const FakeTello& tello, const std::string& more,
                               const std::string& response_timeout) {
  return "  type: tello\n"
         "  address: 127.0.0.1\n"
         "  command_port: " +
         std::to_string(tello.commandPort()) +
         "\n"
         "  state_port: " +
         std::to_string(tello.statePort()) +
         "\n"
         "  camera: {source: " +
         videoFile() +
         ", loop: true}\n"
         "  response_timeout: " +
         response_timeout +
         "\n"
         "  watchdog_timeout: 0.3\n" +
         more;
}

inline RobotConfig telloConfig(const FakeTello& tello, const std::string& more = "",
                               const std::string& response_timeout = "1") {
  return robotFrom(telloDriver(tello, more, response_timeout), "holonomic");
}

}  // namespace gnm::test
