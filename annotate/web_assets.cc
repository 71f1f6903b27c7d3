#include "annotate/web_assets.h"

#include <cstddef>

namespace org::annotate {
namespace internal {
struct EmbeddedFile {
  const char* name;
  const unsigned char* data;
  size_t size;
};
// Defined in the generated web_assets_data.cc; ends with a null entry.
extern const EmbeddedFile kEmbeddedFiles[];
}  // namespace internal

namespace {

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

WebAsset ToAsset(const internal::EmbeddedFile& f) {
  const std::string_view name(f.name);
  return WebAsset{name, std::string_view(reinterpret_cast<const char*>(f.data), f.size), MimeTypeFor(name)};
}

}  // namespace

std::string_view MimeTypeFor(std::string_view name) {
  if (EndsWith(name, ".html")) return "text/html; charset=utf-8";
  if (EndsWith(name, ".js")) return "text/javascript; charset=utf-8";
  if (EndsWith(name, ".css")) return "text/css; charset=utf-8";
  if (EndsWith(name, ".png")) return "image/png";
  if (EndsWith(name, ".svg")) return "image/svg+xml";
  if (EndsWith(name, ".json")) return "application/json";
  return "application/octet-stream";
}

std::optional<WebAsset> FindWebAsset(std::string_view name) {
  for (const internal::EmbeddedFile* f = internal::kEmbeddedFiles; f->name != nullptr; ++f) {
    if (name == f->name) return ToAsset(*f);
  }
  return std::nullopt;
}

std::vector<WebAsset> WebAssets() {
  std::vector<WebAsset> out;
  for (const internal::EmbeddedFile* f = internal::kEmbeddedFiles; f->name != nullptr; ++f) out.push_back(ToAsset(*f));
  return out;
}

}  // namespace org::annotate
