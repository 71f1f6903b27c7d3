#pragma once

// Keeping the annotation server inside its dataset root.
//
// Every file the server reads or writes is checked here first: a path given
// relative to ROOT must not be absolute, must not contain a ".." (or ".")
// component, and once symbolic links are resolved (the longest existing
// prefix through std::filesystem::canonical, the rest lexically) it must
// still lie below canonical(ROOT). So "../x", "image/../../x", "/etc/passwd"
// and a link under ROOT that points outside are all refused.

#include <filesystem>
#include <optional>
#include <string>

namespace org::annotate {

// True if `path` (absolute or relative to the working directory), with its
// symbolic links resolved, is `root` or below it. *why says why not.
bool IsInsideRoot(const std::filesystem::path& root, const std::filesystem::path& path, std::string* why = nullptr);

// ROOT / relative, if `relative` is a plain relative path (no "..", ".",
// empty or absolute component) that stays inside ROOT after resolving links;
// nullopt with the reason in *why otherwise.
std::optional<std::filesystem::path> ResolveUnderRoot(const std::filesystem::path& root, const std::string& relative,
                                                      std::string* why = nullptr);

// True if a request path (as sent, before or after percent-decoding) names
// a parent or current folder ("..", "."), or holds an encoded dot, slash,
// backslash or NUL ("%2e", "%2f", "%5c", "%00") or a backslash: such paths
// are refused before routing.
bool HasDotSegment(const std::string& request_path);

}  // namespace org::annotate
