#include "core/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <atomic>
#include <memory>

namespace org {
namespace {

std::atomic<Verbosity>& VerbosityState() {
  static std::atomic<Verbosity> verbosity{Verbosity::kNormal};
  return verbosity;
}

std::shared_ptr<spdlog::logger> MakeLogger() {
  auto logger = spdlog::stderr_color_mt("org");
  logger->set_pattern("%^[%l]%$ %v");
  logger->set_level(spdlog::level::info);
  return logger;
}

}  // namespace

spdlog::logger& Log() {
  static std::shared_ptr<spdlog::logger> logger = MakeLogger();
  return *logger;
}

void SetVerbosity(Verbosity verbosity) {
  VerbosityState() = verbosity;
  switch (verbosity) {
    case Verbosity::kQuiet: Log().set_level(spdlog::level::err); break;
    case Verbosity::kNormal: Log().set_level(spdlog::level::info); break;
    case Verbosity::kVerbose: Log().set_level(spdlog::level::debug); break;
  }
}

Verbosity GetVerbosity() { return VerbosityState(); }

}  // namespace org
