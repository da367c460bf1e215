#pragma once
// The process driver's test bridge (tests/robots/bridges/test_bridge.py): a folder for its log
// and frames, and the driver section that runs it.

#include <filesystem>
#include <string>

#include "tests/support/run_gnm.h"

namespace gnm::test {

struct Bridge {
  std::filesystem::path dir;
  std::string log;
};

inline Bridge makeBridgeDir(const std::string& name) {
  Bridge b{tempDir(name), ""};
  b.log = (b.dir / "bridge.log").string();
  std::filesystem::create_directories(b.dir / "frames");
  return b;
}

// A generous frame grace, so a loaded machine that delays the bridge's frames does not fault a
// test about something else; the stall test sets its own.
inline std::string processDriver(const Bridge& b, const std::string& extra_args,
                                 const std::string& more = "",
                                 const std::string& frame_grace = "1.0") {
  return "  type: process\n"
         "  watchdog_timeout: 0.2\n"
         "  frame_grace: " +
         frame_grace + "\n" +
         // A test's own startup_timeout in `more` replaces this one (a key appears once).
         (more.find("startup_timeout") == std::string::npos ? "  startup_timeout: 3\n" : "") +
         "  command: " GNM_PYTHON
         "\n"
         "  args: [" +
         sourcePath("tests/robots/bridges/test_bridge.py") + ", --log, " + b.log + extra_args +
         "]\n" + more;
}

inline std::string withFrames(const Bridge& b) {
  return ", --frames, " + (b.dir / "frames").string();
}

}  // namespace gnm::test
