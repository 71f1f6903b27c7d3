#pragma once

namespace org {
// The suite's version (also `org --version` and provenance entries).
inline constexpr const char* kVersion = "0.1.0";
}  // namespace org
