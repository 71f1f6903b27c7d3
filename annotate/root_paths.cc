#include "annotate/root_paths.h"

#include <system_error>

namespace org::annotate {
namespace fs = std::filesystem;
namespace {

void SetWhy(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
}

// canonical() of the longest existing prefix of `path`, the rest appended
// lexically (weakly_canonical, but failing closed on errors).
std::optional<fs::path> ResolveLinks(const fs::path& path) {
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) return std::nullopt;
  return resolved.lexically_normal();
}

}  // namespace

bool IsInsideRoot(const fs::path& root, const fs::path& path, std::string* why) {
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) {
    SetWhy(why, "dataset root " + root.string() + " cannot be resolved: " + ec.message());
    return false;
  }
  const std::optional<fs::path> resolved = ResolveLinks(path);
  if (!resolved) {
    SetWhy(why, path.string() + " cannot be resolved");
    return false;
  }
  auto r = canonical_root.begin();
  auto p = resolved->begin();
  for (; r != canonical_root.end(); ++r, ++p) {
    if (p == resolved->end() || *r != *p) {
      SetWhy(why, path.string() + " resolves to " + resolved->string() + ", outside the dataset root " +
                      canonical_root.string());
      return false;
    }
  }
  return true;
}

std::optional<fs::path> ResolveUnderRoot(const fs::path& root, const std::string& relative, std::string* why) {
  if (relative.empty()) {
    SetWhy(why, "empty path");
    return std::nullopt;
  }
  if (relative.find('\0') != std::string::npos || relative.find('\\') != std::string::npos) {
    SetWhy(why, "path '" + relative + "' contains a NUL or backslash");
    return std::nullopt;
  }
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_path()) {
    SetWhy(why, "path '" + relative + "' is absolute; expected a path relative to the dataset root");
    return std::nullopt;
  }
  for (const fs::path& part : rel) {
    const std::string s = part.string();
    if (s == ".." || s == ".") {
      SetWhy(why, "path '" + relative + "' contains '" + s + "'; expected a plain path below the dataset root");
      return std::nullopt;
    }
  }
  const fs::path full = root / rel;
  if (!IsInsideRoot(root, full, why)) return std::nullopt;
  return full;
}

bool HasDotSegment(const std::string& path) {
  std::string lowered;
  for (char c : path) lowered += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* encoded : {"%2e", "%2f", "%5c", "\\", "%00"}) {
    if (lowered.find(encoded) != std::string::npos) return true;
  }
  if (path.find('\0') != std::string::npos) return true;
  size_t start = 0;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    const std::string part = path.substr(start, end - start);
    if (part == ".." || part == ".") return true;
    start = end + 1;
  }
  return false;
}

}  // namespace org::annotate
