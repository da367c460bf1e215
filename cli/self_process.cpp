// Runs the gnm binary itself as a child process, for the demos (cli/self_process.h).
#include "cli/self_process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>

namespace gnm::cli {
namespace fs = std::filesystem;

int runSelfStatus(const std::vector<std::string>& args, const fs::path& log,
                  const std::string& what) {
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<std::string> all{self};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, self.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("demo: cannot run " + self + " for " + what);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status))
    throw std::runtime_error("demo: " + what + " was killed" +
                             (log.empty() ? std::string() : " (see " + log.string() + ")"));
  return WEXITSTATUS(status);
}

void runSelf(const std::vector<std::string>& args, const fs::path& log, const std::string& what) {
  if (runSelfStatus(args, log, what) != 0)
    throw std::runtime_error("demo: " + what + " failed (see " + log.string() + ")");
}

}  // namespace gnm::cli
