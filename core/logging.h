#pragma once

namespace gnm {

enum class Verbosity { kQuiet, kNormal, kVerbose };

// Sets up the process's log sink: messages go to stderr so that stdout stays for results and
// --json output. Quiet shows errors only; verbose adds debug messages.
void setupLogging(Verbosity verbosity);

}  // namespace gnm
