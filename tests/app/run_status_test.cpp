#include "app/run_status.h"

#include <gtest/gtest.h>

namespace gnm::app {
namespace {

TEST(RunStatus, TheStatusLineNamesNodeSubgoalCommandAndMode) {
  RunLogStep s;
  s.t = 12.3;
  s.node = 14;
  s.distance = 1.2;
  s.subgoal = 16;
  s.subgoal_distance = 2.8;
  s.remaining = 6;
  s.command.v = 0.18;
  s.command.w = -0.05;
  s.mode = "driving";
  const std::string line = statusLine(s, 9.7);
  for (const char* part : {"t   12.3 s", "node 14 (1.2)", "subgoal 16 (2.8)", "6 to go", "v +0.18",
                           "w -0.05", "9.7 Hz", "driving"})
    EXPECT_NE(line.find(part), std::string::npos) << part << " in " << line;
}

TEST(RunStatus, JsonLinesForEventsAndTheResult) {
  EXPECT_EQ(eventJsonLine({1.5, "collision", "bumped \"it\""}),
            R"({"event":"collision","t":1.5,"message":"bumped \"it\""})");
  NavigationResult r;
  r.outcome = RunOutcome::kReached;
  r.reason = "seen";
  r.steps = 40;
  r.duration = 10;
  const std::string line = resultJsonLine(r, "node 7", "runs/a");
  EXPECT_NE(line.find(R"("reached":true)"), std::string::npos) << line;
  EXPECT_NE(line.find(R"("last_node":null)"), std::string::npos) << line;
  EXPECT_NE(line.find(R"("log":"runs/a")"), std::string::npos) << line;
}

}  // namespace
}  // namespace gnm::app
