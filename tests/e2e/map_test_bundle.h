#pragma once

// A GNM bundle for end-to-end map tests that need a model through the real binary.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "tests/support/run_gnm.h"

namespace gnm::test {

// A small random GNM bundle (width 0.25), exported once per build tree and kept; remade when the
// export script is newer than it. Made in a scratch folder and renamed, so parallel tests never
// see half of one; a lock file keeps parallel tests from making it twice.
inline std::string randomGnmBundle() {
  const std::filesystem::path dir = std::filesystem::path(GNM_TEST_TMP) / "map_model_bundle";
  const std::filesystem::path yaml = dir / "gnm_random.yaml";
  const std::filesystem::path script = sourcePath("scripts/export_gnm.py");
  std::filesystem::create_directories(GNM_TEST_TMP);
  const int lock = open((std::filesystem::path(GNM_TEST_TMP) / "map_model_bundle.lock").c_str(),
                        O_CREAT | O_RDWR, 0644);
  flock(lock, LOCK_EX);
  struct Unlock {
    int fd;
    ~Unlock() {
      flock(fd, LOCK_UN);
      close(fd);
    }
  } unlock{lock};
  if (std::filesystem::exists(yaml) &&
      std::filesystem::last_write_time(yaml) >= std::filesystem::last_write_time(script))
    return yaml.string();
  const std::filesystem::path scratch =
      std::filesystem::path(GNM_TEST_TMP) / ("map_model_bundle.tmp" + std::to_string(getpid()));
  std::filesystem::remove_all(scratch);
  std::filesystem::create_directories(scratch);
  const std::string py = shellQuote(GNM_PYTHON);
  const RunResult r = runCommand(
      py + " " + shellQuote(sourcePath("scripts/make_authors_checkpoint.py")) + " --out " +
      shellQuote((scratch / "gnm_random.pth").string()) + " --seed 11 && " + py + " " +
      shellQuote(script.string()) + " " + shellQuote((scratch / "gnm_random.pth").string()) +
      " --out " + shellQuote((scratch / "gnm_random").string()));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::filesystem::remove_all(dir);
  std::filesystem::rename(scratch, dir);
  return yaml.string();
}

}  // namespace gnm::test
