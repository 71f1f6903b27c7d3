#include "annotate/request_body.h"

#include <charconv>
#include <cmath>

namespace org::annotate {
using nlohmann::json;

std::string MediaType(const std::string& content_type) {
  std::string type = content_type.substr(0, content_type.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
  size_t start = 0;
  while (start < type.size() && (type[start] == ' ' || type[start] == '\t')) ++start;
  type = type.substr(start);
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return type;
}

BodyVerdict CheckBodyHeaders(const BodyRule& rule, const std::string& content_type,
                             const std::optional<size_t>& content_length) {
  const bool has_body = content_length.value_or(1) > 0;
  if (rule.max_bytes == 0 && !rule.exact_bytes) {
    if (has_body && content_length) {
      return {413, "expected no body (" + rule.what + "), got " + std::to_string(*content_length) + " bytes"};
    }
    return {};
  }
  const std::string type = MediaType(content_type);
  if (type != rule.content_type) {
    return {415, "expected Content-Type " + rule.content_type + " (" + rule.what + "), got " +
                     (type.empty() ? std::string("none") : "'" + content_type.substr(0, 100) + "'")};
  }
  if (!content_length) return {};
  if (rule.exact_bytes && *content_length != *rule.exact_bytes) {
    return {*content_length > *rule.exact_bytes ? 413 : 400,
            "expected " + std::to_string(*rule.exact_bytes) + " bytes (" + rule.what + "), got Content-Length " +
                std::to_string(*content_length)};
  }
  if (!rule.exact_bytes && *content_length > rule.max_bytes) {
    return {413, "expected at most " + std::to_string(rule.max_bytes) + " bytes (" + rule.what +
                     "), got Content-Length " + std::to_string(*content_length)};
  }
  return {};
}

std::optional<size_t> ParseIndex(const std::string& text) {
  size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<size_t> ParseContentLength(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return ParseIndex(text);
}

std::optional<json> ParseJsonText(const std::string& text, std::string* why) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    *why = std::string("malformed JSON body: ") + e.what();
    return std::nullopt;
  }
}

std::vector<GroundPointPair> ParsePairsBody(const json& body, int width_a, int height_a, int width_b, int height_b,
                                            std::string* why) {
  std::vector<GroundPointPair> pairs;
  if (!body.is_object() || !body.contains("pairs") || !body["pairs"].is_array()) {
    *why = "expected {\"pairs\": [[ua, va, ub, vb], ...]}";
    return {};
  }
  const json& list = body["pairs"];
  if (list.size() > 10000) {
    *why = "too many pairs (" + std::to_string(list.size()) + ", at most 10000)";
    return {};
  }
  auto inside = [](double u, double w) { return u >= -0.5 && u <= w - 0.5; };
  for (size_t i = 0; i < list.size(); ++i) {
    const json& p = list[i];
    const std::string at = "pairs[" + std::to_string(i) + "]";
    if (!p.is_array() || p.size() != 4) {
      *why = at + ": expected [ua, va, ub, vb]";
      return {};
    }
    double v[4];
    for (int k = 0; k < 4; ++k) {
      if (!p[k].is_number()) {
        *why = at + ": expected 4 numbers";
        return {};
      }
      v[k] = p[k].get<double>();
      if (!std::isfinite(v[k])) {
        *why = at + ": expected finite numbers";
        return {};
      }
    }
    if (!inside(v[0], width_a) || !inside(v[1], height_a) || !inside(v[2], width_b) || !inside(v[3], height_b)) {
      *why = at + ": a point lies outside its image (" + std::to_string(width_a) + "x" + std::to_string(height_a) +
             " and " + std::to_string(width_b) + "x" + std::to_string(height_b) + ")";
      return {};
    }
    GroundPointPair pair;
    pair.pixel_a = Eigen::Vector2d(v[0], v[1]);
    pair.pixel_b = Eigen::Vector2d(v[2], v[3]);
    pairs.push_back(pair);
  }
  why->clear();
  return pairs;
}

}  // namespace org::annotate
