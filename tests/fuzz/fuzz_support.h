#pragma once

// Shared by the libFuzzer targets of tests/fuzz/ (built and run by
// scripts/fuzz-all with clang++ -fsanitize=fuzzer,address,undefined; not
// part of the CMake build): readers that take a path get the input through
// one scratch file per process, and broken invariants trap.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace org::fuzz {

inline void Require(bool condition) {
  if (!condition) __builtin_trap();
}

// Writes the input to <tmp>/org_fuzz_<pid>/<name> and returns that path.
inline std::filesystem::path ScratchFile(const uint8_t* data, size_t size, const std::string& name) {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp != nullptr ? tmp : "/tmp") /
                              ("org_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path path = dir / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

}  // namespace org::fuzz
