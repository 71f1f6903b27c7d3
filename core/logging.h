#pragma once

// Logging for the suite: spdlog to stderr, level set once by the `org`
// command from -v/--verbose and --quiet. Libraries log through org::Log()
// and never print to stdout (stdout is for a command's results).

#include <spdlog/spdlog.h>

namespace org {

enum class Verbosity { kQuiet, kNormal, kVerbose };

// Configures the shared logger (idempotent).
void SetVerbosity(Verbosity verbosity);
Verbosity GetVerbosity();

// The suite's logger ("org", stderr, "[level] message").
spdlog::logger& Log();

}  // namespace org
