#pragma once

// The annotation pages' static files (annotate/web/*: HTML, JS, CSS),
// compiled into the library by annotate/embed_web.cmake, so that `org
// annotate` needs nothing beside the binary (also over SSH on the robot).
// Lookup is by exact file name only: there is no path to traverse.

#include <optional>
#include <string_view>
#include <vector>

namespace org::annotate {

struct WebAsset {
  std::string_view name;       // "labels.html"
  std::string_view data;       // the file's bytes
  std::string_view mime_type;  // from the extension, e.g. "text/html; charset=utf-8"
};

// The embedded file called `name` (no folders); nullopt if there is none.
std::optional<WebAsset> FindWebAsset(std::string_view name);
// Every embedded file, sorted by name.
std::vector<WebAsset> WebAssets();
// MIME type for a file name's extension ("application/octet-stream" if unknown).
std::string_view MimeTypeFor(std::string_view name);

}  // namespace org::annotate
