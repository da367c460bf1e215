#include "robots/drivers/latest_frame.h"

#include <chrono>

#include "core/clock.h"

namespace gnm {

void LatestFrame::publish(cv::Mat image, double stamp) {
  {
    std::lock_guard lock(mutex_);
    latest_.image = std::move(image);
    latest_.stamp = stamp;
    ++latest_.sequence;
  }
  arrived_.notify_all();
}

std::optional<LatestFrame::Image> LatestFrame::waitNewer(std::uint64_t after, double deadline) {
  std::unique_lock lock(mutex_);
  const SteadyClock clock;
  while (latest_.sequence <= after && !closed_) {
    const double left = deadline - clock.now();
    if (left <= 0) return std::nullopt;
    arrived_.wait_for(lock, std::chrono::duration<double>(left));
  }
  if (latest_.sequence <= after) return std::nullopt;
  Image out = latest_;
  out.image = latest_.image.clone();  // the producer may write the next image into its buffer
  return out;
}

void LatestFrame::close(const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    if (!closed_) closed_ = reason;
  }
  arrived_.notify_all();
}

std::optional<std::string> LatestFrame::closedReason() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

std::uint64_t LatestFrame::published() const {
  std::lock_guard lock(mutex_);
  return latest_.sequence;
}

}  // namespace gnm
