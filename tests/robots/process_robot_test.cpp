#include "robots/drivers/process_robot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "core/errors.h"
#include "tests/robots/driver_test_support.h"
#include "tests/robots/test_bridge.h"
#include "tests/support/run_gnm.h"

namespace gnm {
namespace {

using test::Bridge;
using test::makeBridgeDir;
using test::processDriver;
using test::withFrames;

using ::testing::HasSubstr;

TEST(ProcessRobot, FramesOdometryAndCommandsFlowThroughTheProtocol) {
  const Bridge b = makeBridgeDir("process_flow");
  {
    ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b))));
    robot.start();
    const auto first = robot.nextFrame(2.0);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->image.cols, 32);  // the bridge's 64x48 made the config's 32x24 once
    EXPECT_EQ(first->image.rows, 24);
    EXPECT_EQ(first->image.type(), CV_8UC3);
    // The bridge's left half is red (BGR 0,0,r): read as an image, not as bytes.
    const cv::Vec3b left = first->image.at<cv::Vec3b>(12, 4);
    EXPECT_EQ(left[0], 0);
    EXPECT_GT(left[2], 90);
    robot.command({0.25, 0.0, 0.5});
    for (int i = 0; i < 5; ++i) {
      robot.command({0.25, 0.0, 0.5});
      ASSERT_TRUE(robot.nextFrame(1.0));
    }
    EXPECT_GT(robot.odometry().x(), 0.01);
    EXPECT_GT(robot.odometry().yaw(), 0.01);
    // Frames come at the config's 10 Hz, not the bridge's 20, on average: after a late frame the
    // driver may deliver the next one half a period on (HardwareRobot::nextFrame), so one gap
    // alone can be the bridge's. No upper bound: a loaded machine, or a sanitizer build, delays
    // the bridge's frames, which says nothing of the driver.
    const auto a = robot.nextFrame(1.0);
    std::optional<Frame> c;
    for (int i = 0; i < 4; ++i) {
      c = robot.nextFrame(1.0);
      ASSERT_TRUE(c);
    }
    ASSERT_TRUE(a);
    EXPECT_GE((c->stamp - a->stamp) / 4, 0.075);
    EXPECT_EQ(c->sequence, a->sequence + 4);
    // Commands are clamped to max_v / max_w before they go out.
    robot.command({2.0, 0.0, -5.0});
  }
  const std::string log = test::readText(b.log);
  EXPECT_THAT(log, HasSubstr("hello 1 bench 10"));
  EXPECT_THAT(log, HasSubstr("cmd 0.2500 0.0000 0.5000\n"));
  EXPECT_THAT(log, HasSubstr("cmd 0.5000 0.0000 -1.0000\n"));
  // On exit the robot is stopped, then the bridge is told to quit.
  EXPECT_THAT(log, HasSubstr("stop\nquit\n"));
  EXPECT_THAT(log, HasSubstr("exit"));
}

TEST(ProcessRobot, WatchdogStopsTheBaseWhenCommandsStop) {
  const Bridge b = makeBridgeDir("process_watchdog");
  ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b))));
  robot.start();
  robot.command({0.3, 0.0, 0.0});
  ASSERT_TRUE(test::eventually([&] {
    for (const auto& e : robot.pollEvents())
      if (e.message.find("watchdog") != std::string::npos) return true;
    return false;
  }));
  // The stop went down the bridge's stdin before the event; the bridge logs it when it reads it.
  EXPECT_TRUE(test::eventually([&] {
    return test::readText(b.log).find("cmd 0.3000 0.0000 0.0000\nstop\n") != std::string::npos;
  })) << test::readText(b.log);
  // A new command moves it again.
  robot.command({0.1, 0.0, 0.0});
  EXPECT_TRUE(test::eventually(
      [&] { return test::readText(b.log).find("cmd 0.1000") != std::string::npos; }));
}

TEST(ProcessRobot, ACommandThatDoesNotExistIsBadInput) {
  const Bridge b = makeBridgeDir("process_missing");
  ProcessRobot robot(test::robotFrom("  type: process\n  command: /nonexistent/gnm-bridge\n"));
  try {
    robot.start();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot run '/nonexistent/gnm-bridge'"));
    EXPECT_THAT(e.what(), HasSubstr("No such file or directory"));
  }
}

TEST(ProcessRobot, ABridgeThatDiesIsAFaultThatStopsTheRun) {
  const Bridge b = makeBridgeDir("process_dies");
  ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b) + ", --die-after, 2")));
  robot.start();
  try {
    for (int i = 0; i < 50; ++i) {
      robot.command({0.1, 0.0, 0.0});
      robot.nextFrame(0.5);
    }
    FAIL() << "expected RobotFault";
  } catch (const RobotFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("exited with status 3"));
    EXPECT_THAT(e.what(), HasSubstr("robot stopped"));
  }
  bool fault_event = false;
  for (const auto& e : robot.pollEvents()) fault_event |= e.kind == RobotEvent::Kind::kFault;
  EXPECT_TRUE(fault_event);
  // Commands after a fault go nowhere and do not throw.
  robot.command({0.1, 0.0, 0.0});
}

// The bridge's log lines ("<monotonic time> <line>", --log-times), parsed.
struct LoggedLine {
  double time = 0;
  std::string text;
};
std::vector<LoggedLine> timedLog(const std::string& path) {
  std::vector<LoggedLine> out;
  std::istringstream in(test::readText(path));
  std::string line;
  while (std::getline(in, line)) {
    const auto space = line.find(' ');
    if (space == std::string::npos) continue;
    out.push_back({std::stod(line.substr(0, space)), line.substr(space + 1)});
  }
  return out;
}

// Issue 20, finding 6: a hung bridge (alive, no frames) stopped the robot only after about 3
// control periods, a moving command could still go out after the fault, and gnm exited 5-7.6 s
// later. Now the driver faults one frame period plus driver.frame_grace after the last frame, the
// stop goes out at once, nothing moves after it, and a bridge that ignores quit, EOF and SIGTERM
// is gone within a second.
TEST(ProcessRobot, AHungBridgeFaultsInOnePeriodPlusTheGraceAndNothingMovesAfter) {
  const Bridge b = makeBridgeDir("process_hung");
  constexpr double kGrace = 0.1;         // s (frame period 0.1 s at the test robot's 10 Hz)
  constexpr double kPeriod = 0.1;        // s
  constexpr double kLoadedSlack = 0.25;  // s: a loaded machine's scheduling, not the driver's
  std::optional<ProcessRobot> robot;
  robot.emplace(test::robotFrom(
      processDriver(b, withFrames(b) + ", --hang-after-frames, 10, --ignore-quit, --log-times", "",
                    std::to_string(kGrace))));
  robot->start();
  // Commands from another thread, a thousand a second (a hundred per frame), so one in flight
  // meets the fault. Not a busy loop: on a loaded 2-core machine that flooded the bridge's stdin
  // and starved it of the time to send its frames.
  std::atomic<bool> commanding{true};
  std::thread commander([&] {
    while (commanding) {
      robot->command({0.2, 0.0, 0.3});
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::string fault;
  try {
    for (int i = 0; i < 100; ++i) robot->nextFrame(0.5);
  } catch (const RobotFault& e) {
    fault = e.what();
  }
  commanding = false;
  commander.join();
  EXPECT_THAT(fault, HasSubstr("no camera frame for"));
  const auto t0 = std::chrono::steady_clock::now();
  robot.reset();  // stop, quit, SIGTERM (ignored), SIGKILL
  const double exit_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(exit_s, 1.0);
  const auto log = timedLog(b.log);
  double last_frame = -1, first_stop = -1;
  std::size_t stop_at = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (log[i].text.rfind("sent frame", 0) == 0) last_frame = log[i].time;
    if (log[i].text == "stop" && first_stop < 0) {
      first_stop = log[i].time;
      stop_at = i;
    }
  }
  ASSERT_GT(last_frame, 0);
  ASSERT_GT(first_stop, 0) << test::readText(b.log);
  EXPECT_LE(first_stop - last_frame, kPeriod + kGrace + kPeriod + kLoadedSlack)
      << "stop " << first_stop - last_frame << " s after the last frame";
  for (std::size_t i = stop_at; i < log.size(); ++i)
    EXPECT_NE(log[i].text.rfind("cmd ", 0), 0u)
        << "a command after the fault's stop: " << log[i].text;
}

// Issue 20, finding 7: a bridge printing NUL and 0xFF bytes put invalid UTF-8 into
// events.jsonl. The driver hands on printable text only.
TEST(ProcessRobot, BinaryFromTheBridgeReachesEventsAsPrintableText) {
  const Bridge b = makeBridgeDir("process_binary");
  ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b) + ", --binary-info")));
  robot.start();
  std::string message;
  EXPECT_TRUE(test::eventually([&] {
    for (const auto& e : robot.pollEvents())
      if (e.message.find("bytes") != std::string::npos) message = e.message;
    return !message.empty();
  }));
  EXPECT_EQ(message, "bytes ??? \"quoted\" ?[31m");
}

TEST(ProcessRobot, GarbageFromTheBridgeIsAFault) {
  const Bridge b = makeBridgeDir("process_garbage");
  ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b) + ", --garbage-after, 1")));
  robot.start();
  robot.command({0.1, 0.0, 0.0});
  try {
    for (int i = 0; i < 50; ++i) robot.nextFrame(0.5);
    FAIL() << "expected RobotFault";
  } catch (const RobotFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("'velocity is 0.2 or so' is not in the protocol"));
  }
  EXPECT_TRUE(test::eventually([&] {
    return test::readText(b.log).find("cmd 0.1000 0.0000 0.0000\nstop") != std::string::npos;
  }));
}

TEST(ProcessRobot, BridgeEventsReachTheConsumer) {
  const Bridge b = makeBridgeDir("process_events");
  ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b) + ", --collide-after, 1")));
  robot.start();
  robot.command({0.1, 0.0, 0.0});
  EXPECT_TRUE(test::eventually([&] {
    for (const auto& e : robot.pollEvents())
      if (e.kind == RobotEvent::Kind::kCollision && e.message == "collision: front bumper")
        return true;
    return false;
  }));
}

TEST(ProcessRobot, AReportedFaultEndsTheRun) {
  const Bridge b = makeBridgeDir("process_fault");
  ProcessRobot robot(test::robotFrom(processDriver(b, withFrames(b) + ", --fault-after, 1")));
  robot.start();
  robot.command({0.1, 0.0, 0.0});
  EXPECT_THROW(
      {
        for (int i = 0; i < 50; ++i) robot.nextFrame(0.5);
      },
      RobotFault);
  EXPECT_THAT(*robot.faultReason(), HasSubstr("emergency stop pressed"));
}

TEST(ProcessRobot, ASilentOrUnhealthyBridgeFailsToStart) {
  const Bridge b = makeBridgeDir("process_silent");
  {
    ProcessRobot robot(test::robotFrom(
        processDriver(b, ", --silent", "  startup_timeout: 0.5\n").replace(0, 0, "")));
    try {
      robot.start();
      FAIL() << "expected RobotFault";
    } catch (const RobotFault& e) {
      EXPECT_THAT(e.what(), HasSubstr("sent no `health ok` within"));
    }
  }
  ProcessRobot robot(test::robotFrom(processDriver(b, ", --unhealthy")));
  try {
    robot.start();
    FAIL() << "expected RobotFault";
  } catch (const RobotFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("the bridge reports: motor driver overheated"));
  }
}

// A camera from a video file, replayed at the config's rate, for a bridge that sends no frames.
TEST(ProcessRobot, ImagesFromAVideoFileCamera) {
  const Bridge b = makeBridgeDir("process_camera");
  const std::string video = (b.dir / "clip.avi").string();
  {
    cv::VideoWriter writer(video, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                           30.0, cv::Size(80, 60));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 60; ++i) writer.write(cv::Mat(60, 80, CV_8UC3, cv::Scalar(i * 4, 50, 200)));
  }
  ProcessRobot robot(test::robotFrom(
      processDriver(b, "", "  camera: {source: " + video + ", replay_rate: 40}\n")));
  robot.start();
  const auto f = robot.nextFrame(2.0);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->image.size(), cv::Size(32, 24));
  EXPECT_NEAR(f->image.at<cv::Vec3b>(5, 5)[2], 200, 12);
  // The file ends after 1.5 s at 40 fps: the run ends with that reason.
  try {
    for (int i = 0; i < 40; ++i) robot.nextFrame(1.0);
    FAIL() << "expected RobotFault";
  } catch (const RobotFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("the video ended"));
  }
}

TEST(ProcessRobot, AMissingCameraFileIsAConfigError) {
  const Bridge b = makeBridgeDir("process_nocam");
  try {
    ProcessRobot robot(test::robotFrom(processDriver(b, "", "  camera: /no/such/clip.mp4\n")));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bench.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("driver.camera"));
    EXPECT_THAT(e.what(), HasSubstr("no file /no/such/clip.mp4"));
  }
  EXPECT_THROW(ProcessRobot(test::robotFrom(processDriver(b, "", "  camera: /dev/video97\n"))),
               ConfigError);
}

}  // namespace
}  // namespace gnm
