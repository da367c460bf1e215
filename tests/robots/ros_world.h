#pragma once
// A ROS 1 master and the test robot node (tests/robots/bridges/ros_test_node.py), each a real
// process on loopback, for the ros driver's tests. roscpp talks to one master per process, so
// each test that makes one runs in a process of its own (CTest runs every test apart).
#ifdef GNM_HAVE_ROS

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "robots/drivers/child_process.h"
#include "robots/robot_config.h"
#include "tests/robots/driver_test_support.h"
#include "tests/support/run_gnm.h"

namespace gnm::test {

inline int freeTcpPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// A master and the test robot node, each a real process.
struct RosWorld {
  explicit RosWorld(const std::string& name, const std::string& encoding = "rgb8")
      : dir(tempDir(name)), port(freeTcpPort()) {
    uri = "http://127.0.0.1:" + std::to_string(port);
    log = (dir / "twists.log").string();
    const std::string env_home = "ROS_HOME=" + dir.string();
    master = std::make_unique<ChildProcess>(
        std::vector<std::string>{"/usr/bin/env", env_home, "rosmaster", "--core", "-p",
                                 std::to_string(port)},
        dir.string());
    node = std::make_unique<ChildProcess>(
        std::vector<std::string>{"/usr/bin/env", env_home, "ROS_MASTER_URI=" + uri,
                                 "ROS_IP=127.0.0.1", GNM_PYTHON,
                                 sourcePath("tests/robots/bridges/ros_test_node.py"), "--log", log,
                                 "--encoding", encoding},
        dir.string());
  }
  RobotConfig config(const std::string& more = "") const {
    return robotFrom("  type: ros\n  master_uri: " + uri +
                     "\n  startup_timeout: 15\n  watchdog_timeout: 0.3\n" + more);
  }
  std::filesystem::path dir;
  int port;
  std::string uri, log;
  std::unique_ptr<ChildProcess> master, node;
};

}  // namespace gnm::test

#endif  // GNM_HAVE_ROS
