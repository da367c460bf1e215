#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gnm::cli {

// Runs this same gnm binary with `args` (the very code paths the commands use) and waits for it.
// Its output is appended to `log`, or goes to this process's stdout and stderr when `log` is
// empty. Returns its exit code; std::runtime_error when it cannot start or is killed.
int runSelfStatus(const std::vector<std::string>& args, const std::filesystem::path& log,
                  const std::string& what);

// The same, for a step that must succeed: std::runtime_error naming `what` and the log otherwise.
void runSelf(const std::vector<std::string>& args, const std::filesystem::path& log,
             const std::string& what);

}  // namespace gnm::cli
