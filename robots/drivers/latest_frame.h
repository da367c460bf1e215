#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace gnm {

// A one-image mailbox between a thread that receives images (a camera, a bridge, a ROS
// subscription) and the robot loop: a new image replaces the old one, so a slow consumer always
// gets the newest image and never a queue of stale ones. Stamps are seconds of the steady clock
// at arrival.
class LatestFrame {
 public:
  struct Image {
    cv::Mat image;
    double stamp = 0.0;
    std::uint64_t sequence = 0;  // 1 for the first image, +1 for each one after
  };

  void publish(cv::Mat image, double stamp);
  // The newest image with a sequence above `after`, waiting until wall time `deadline` (steady
  // clock seconds); nullopt on timeout or once closed.
  std::optional<Image> waitNewer(std::uint64_t after, double deadline);
  // No more images will come (the source failed); wakes every waiter.
  void close(const std::string& reason);
  std::optional<std::string> closedReason() const;
  std::uint64_t published() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  Image latest_;
  std::optional<std::string> closed_;
};

}  // namespace gnm
