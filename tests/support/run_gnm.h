#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace gnm::test {

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs a shell command line, capturing stdout+stderr and the exit code.
inline RunResult runCommand(const std::string& command_line) {
  RunResult r;
  FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Runs the real `gnm` binary with the given arguments.
inline RunResult runGnm(const std::vector<std::string>& args) {
  std::string cmd = shellQuote(GNM_BINARY);
  for (const auto& a : args) cmd += " " + shellQuote(a);
  return runCommand(cmd);
}

// The folders tempDir made in this process; removed at exit when every test passed, kept for
// a look otherwise (or always with GNM_KEEP_TEST_TMP=1).
class TempDirs {
 public:
  static TempDirs& instance() {
    static TempDirs dirs;
    return dirs;
  }
  void add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  ~TempDirs() {
    if (std::getenv("GNM_KEEP_TEST_TMP") || ::testing::UnitTest::GetInstance()->Failed()) return;
    std::error_code ec;
    for (const auto& d : dirs_) std::filesystem::remove_all(d, ec);
  }

 private:
  std::vector<std::filesystem::path> dirs_;
};

// A fresh folder for one test's files, under the build tree. CTest runs each test case as its
// own process, several at once, so the folder is per process: two cases never share one.
inline std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::path(GNM_TEST_TMP) / (name + "." + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TempDirs::instance().add(dir);
  return dir;
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

inline std::string sourcePath(const std::string& relative) {
  return std::string(GNM_SOURCE_DIR) + "/" + relative;
}

// Through the real binary: an office world (seed 3) of `size` ("WxD" metres) and a LoCoBot
// route of about `length` metres through it, from the first route seed that has one.
inline void makeOfficeWorldAndRoute(const std::filesystem::path& world,
                                    const std::filesystem::path& route, const std::string& size,
                                    const std::string& length) {
  RunResult r = runGnm({"sim", "world", "generate", "--style", "office", "--seed", "3", "--size",
                        size, "--out", world.string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (int seed = 1; seed < 20; ++seed) {
    r = runGnm({"sim", "world", "route", "--world", world.string(), "--robot", "locobot",
                "--length", length, "--seed", std::to_string(seed), "--out", route.string()});
    if (r.exit_code == 0) break;
  }
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

}  // namespace gnm::test
