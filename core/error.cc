#include "core/error.h"

#include <filesystem>

namespace org {

FormatError::FormatError(const std::string& file, int line, const std::string& what)
    : Error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line), what_(what) {}

FormatError::FormatError(const std::string& file, const std::string& key, const std::string& what)
    : Error(file + ": key '" + key + "': " + what), file_(file), key_(key), what_(what) {}

FormatError::FormatError(const std::string& file, int line, const std::string& key, const std::string& what)
    : Error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": key '" + key + "': " + what),
      file_(file), line_(line), key_(key), what_(what) {}

namespace internal {
void ThrowCheckFailure(const char* file, int line, const char* condition,
                       const std::string& message) {
  std::string name = std::filesystem::path(file).filename().string();
  throw Error("[" + name + ":" + std::to_string(line) + "] Check failed: " + condition +
              (message.empty() ? "" : " " + message));
}
}  // namespace internal

}  // namespace org
