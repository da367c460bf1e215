#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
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

// A fresh folder for one test's files, under the build tree.
inline std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::path(GNM_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

inline std::string sourcePath(const std::string& relative) {
  return std::string(GNM_SOURCE_DIR) + "/" + relative;
}

}  // namespace gnm::test
