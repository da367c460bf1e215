#pragma once

#include <string>

namespace gnm::app {

// A new folder name for a run's output, stamped with the time (UTC) and not yet taken:
// gnm-runs/WHAT-20240501-120000, or ...-2, -3 when that exists.
std::string newRunFolderName(const std::string& what);

}  // namespace gnm::app
