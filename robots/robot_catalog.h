#pragma once

#include <string>
#include <vector>

#include "robots/robot_config.h"

namespace gnm {

// Finds robot files by name. Searched in order: the folders in $GNM_ROBOT_PATH (':'-separated),
// then the examples/robots/ folder of this source tree. A name that is a path to a file is used
// as it is.
class RobotCatalog {
 public:
  RobotCatalog();
  explicit RobotCatalog(std::vector<std::string> search_dirs);

  const std::vector<std::string>& searchDirs() const { return dirs_; }
  // Every *.yaml in the search folders (first found wins for a name), sorted by name.
  std::vector<std::string> files() const;
  // The file for a name or a path; throws InputError naming the folders searched.
  std::string resolve(const std::string& name_or_path) const;
  RobotConfig load(const std::string& name_or_path) const { return RobotConfig::load(resolve(name_or_path)); }

 private:
  std::vector<std::string> dirs_;
};

}  // namespace gnm
