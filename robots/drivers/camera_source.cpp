#include "robots/drivers/camera_source.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "core/clock.h"
#include "robots/drivers/camera_image.h"
#include "robots/robot.h"

namespace gnm {
namespace {

namespace fs = std::filesystem;

bool allDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

int backendFor(CameraSourceSettings::Kind kind) {
  switch (kind) {
    case CameraSourceSettings::Kind::kDevice:
      return cv::CAP_V4L2;
    case CameraSourceSettings::Kind::kGstreamer:
      return cv::CAP_GSTREAMER;
    case CameraSourceSettings::Kind::kUrl:
      return cv::CAP_FFMPEG;
    case CameraSourceSettings::Kind::kFile:
      return cv::CAP_ANY;
  }
  return cv::CAP_ANY;
}

}  // namespace

CameraSourceSettings CameraSourceSettings::fromDriver(const ConfigNode& driver,
                                                      const std::string& robot_file) {
  CameraSourceSettings s;
  std::optional<ConfigNode> section;
  std::string key = "camera";
  if (driver.yaml()["camera"].IsMap()) {
    section = driver.child("camera");
    section->allowOnly({"source", "replay_rate", "loop", "open_timeout"});
    key = "source";
    s.source = section->string("source");
    s.replay_rate = section->numberOr("replay_rate", 0.0, NumberRange::nonNegative());
    s.loop = section->booleanOr("loop", false);
    s.open_timeout = section->numberOr("open_timeout", s.open_timeout, NumberRange::positive());
  } else {
    s.source = driver.string("camera");
  }
  const ConfigNode& where = section ? *section : driver;
  const std::string& src = s.source;
  if (allDigits(src)) {
    s.kind = Kind::kDevice;
    s.device_index = std::stoi(src);
    if (!fs::exists("/dev/video" + src))
      where.fail(key, "a camera device, but /dev/video" + src + " does not exist");
  } else if (src.rfind("/dev/", 0) == 0) {
    s.kind = Kind::kDevice;
    if (!fs::exists(src)) where.fail(key, "a camera device, but " + src + " does not exist");
  } else if (src.find("://") != std::string::npos) {
    s.kind = Kind::kUrl;
    if (!cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
      where.fail(key, "a stream URL needs OpenCV's FFmpeg backend, which this OpenCV lacks");
  } else if (src.find('!') != std::string::npos) {
    s.kind = Kind::kGstreamer;
    if (!cv::videoio_registry::hasBackend(cv::CAP_GSTREAMER))
      where.fail(key,
                 "a GStreamer pipeline needs OpenCV's GStreamer backend, which this OpenCV lacks "
                 "(give a device, a file or a URL)");
  } else {
    s.kind = Kind::kFile;
    fs::path p(src);
    if (p.is_relative() && !robot_file.empty()) p = fs::path(robot_file).parent_path() / p;
    if (!fs::is_regular_file(p))
      where.fail(key, "a camera device, video file, URL or pipeline; no file " + p.string());
    s.source = p.string();
  }
  if (s.kind != Kind::kFile && (s.replay_rate > 0 || s.loop))
    where.fail(key, "replay_rate and loop apply to video files only");
  return s;
}

CameraSourceSettings CameraSourceSettings::url(const std::string& url, double open_timeout) {
  CameraSourceSettings s;
  s.kind = Kind::kUrl;
  s.source = url;
  s.open_timeout = open_timeout;
  return s;
}

std::string CameraSourceSettings::describe() const {
  switch (kind) {
    case Kind::kDevice:
      return "camera device " + (device_index >= 0 ? "/dev/video" + source : source);
    case Kind::kFile:
      return "video file " + source;
    case Kind::kUrl:
      return "stream " + source;
    case Kind::kGstreamer:
      return "GStreamer pipeline '" + source + "'";
  }
  return source;
}

CameraSource::CameraSource(CameraSourceSettings settings, CameraConfig camera)
    : settings_(std::move(settings)), camera_(camera) {}

CameraSource::~CameraSource() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void CameraSource::start() {
  if (running_) return;
  if (settings_.kind == CameraSourceSettings::Kind::kUrl &&
      !cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
    throw RobotFault(settings_.describe() +
                     ": OpenCV was built without its FFmpeg backend, which the stream needs");
  running_ = true;
  thread_ = std::thread([this] { grabLoop(); });
  const SteadyClock clock;
  const auto first = frames_.waitNewer(0, clock.now() + settings_.open_timeout);
  if (first) return;
  const auto why = frames_.closedReason();
  running_ = false;
  if (thread_.joinable()) thread_.join();
  throw RobotFault(why ? *why
                       : settings_.describe() + ": no image within " +
                             std::to_string(settings_.open_timeout).substr(0, 4) + " s");
}

void CameraSource::grabLoop() {
  SteadyClock clock;
  cv::VideoCapture capture;
  const int backend = backendFor(settings_.kind);
  // Opening a stream blocks until the stream answers: the open timeout bounds it where the
  // backend supports it (FFmpeg does).
  const std::vector<int> params = {
      cv::CAP_PROP_OPEN_TIMEOUT_MSEC, static_cast<int>(settings_.open_timeout * 1000),
      cv::CAP_PROP_READ_TIMEOUT_MSEC, static_cast<int>(kReadFailureLimit * 1000)};
  const bool opened = settings_.device_index >= 0
                          ? capture.open(settings_.device_index, backend, params)
                          : capture.open(settings_.source, backend, params);
  if (!opened || !capture.isOpened()) {
    frames_.close(settings_.describe() + ": OpenCV could not open it");
    return;
  }
  double period = 0.0;  // replay pacing for files; devices and streams pace themselves
  if (settings_.kind == CameraSourceSettings::Kind::kFile) {
    const double fps =
        settings_.replay_rate > 0 ? settings_.replay_rate : capture.get(cv::CAP_PROP_FPS);
    period = fps > 0 ? 1.0 / fps : 0.0;
  }
  double next = clock.now();
  double last_good = clock.now();
  cv::Mat raw;
  while (running_) {
    if (!capture.read(raw) || raw.empty()) {
      if (settings_.kind == CameraSourceSettings::Kind::kFile) {
        if (settings_.loop && capture.set(cv::CAP_PROP_POS_FRAMES, 0)) continue;
        frames_.close(settings_.describe() + ": the video ended");
        return;
      }
      if (clock.now() - last_good > kReadFailureLimit) {
        frames_.close(settings_.describe() + ": no image for " +
                      std::to_string(kReadFailureLimit).substr(0, 3) + " s (unplugged or down?)");
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    last_good = clock.now();
    if (period > 0) {
      next += period;
      clock.sleepUntil(next);
      if (clock.now() - next > 1.0) next = clock.now();  // a stall: do not race to catch up
    }
    try {
      frames_.publish(toCameraImage(raw, camera_), clock.now());
    } catch (const std::exception& e) {
      frames_.close(settings_.describe() + ": " + e.what());
      return;
    }
  }
}

}  // namespace gnm
