#pragma once

// The bodies the annotation server accepts (annotate_server.h), checked
// before and after they are read: the Content-Type and Content-Length a
// route expects (so a wrong one is told what was expected and what came,
// before a byte of the body is read), JSON text, and the point-pair lists
// of the ground-pairs page. Pure functions, unit-tested and fuzzed.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/dataset/ground_pairs.h"

namespace org::annotate {

// What a route expects of its body.
struct BodyRule {
  std::string content_type;            // "application/octet-stream" or "application/json"
  std::string what;                    // e.g. "the label: 40x30 raw bytes, one per pixel"
  std::optional<size_t> exact_bytes;   // the body must be exactly this long
  size_t max_bytes = 0;                // otherwise at most this long (0: no body wanted)
};

// Empty if a body with these headers may be read; otherwise the message of
// a 415 (type) or 400/413 (size) error. `content_length` is nullopt when the
// header is missing (chunked bodies are checked after reading).
struct BodyVerdict {
  int status = 0;  // 0: fine
  std::string message;
};
BodyVerdict CheckBodyHeaders(const BodyRule& rule, const std::string& content_type,
                             const std::optional<size_t>& content_length);

// "application/JSON; charset=utf-8" -> "application/json".
std::string MediaType(const std::string& content_type);

// "12" -> 12; nullopt for anything else (sign, spaces, overflow).
std::optional<size_t> ParseIndex(const std::string& text);
// "123" -> 123 for a Content-Length header; nullopt if it is not one.
std::optional<size_t> ParseContentLength(const std::string& text);

// The JSON in `text`, or nullopt with the parser's message in *why.
std::optional<nlohmann::json> ParseJsonText(const std::string& text, std::string* why);

// {"pairs": [[ua, va, ub, vb], ...]} with every point inside its image
// (width_a x height_a and width_b x height_b, pixel centres at integers);
// at most 10000 pairs. Empty *why when fine.
std::vector<GroundPointPair> ParsePairsBody(const nlohmann::json& body, int width_a, int height_a, int width_b,
                                            int height_b, std::string* why);

}  // namespace org::annotate
