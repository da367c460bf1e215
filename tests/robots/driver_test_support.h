#pragma once

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "core/config_node.h"
#include "robots/robot_config.h"

namespace gnm::test {

// A robot file's text with the given driver section (indented YAML, two spaces), for drivers
// made from a string.
inline std::string robotYaml(const std::string& driver, const std::string& drive = "differential") {
  return "name: bench\n"
         "drive: " +
         drive +
         "\n"
         "max_v: 0.5\n"
         "max_w: 1.0\n"
         "frame_rate: 10\n"
         "geometry: {radius: 0.2}\n"
         "camera: {width: 32, height: 24, model: pinhole, fov_deg: 90, mount_height: 0.3}\n"
         "driver:\n" +
         driver;
}

inline RobotConfig robotFrom(const std::string& driver, const std::string& drive = "differential") {
  return RobotConfig::fromNode(ConfigNode::parseString(robotYaml(driver, drive), "bench.yaml"));
}

inline std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Waits until pred() holds or `seconds` pass; returns pred().
template <typename Pred>
bool eventually(Pred pred, double seconds = 3.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace gnm::test
