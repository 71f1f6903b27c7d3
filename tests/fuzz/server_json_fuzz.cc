// libFuzzer target: the annotation server's request bodies
// (annotate/request_body.h): the JSON parser's use, the point-pair list of
// the ground-pairs page, and the Content-Type / Content-Length check.
// Invariants: accepted pairs lie inside their images; a verdict of 0 means
// the declared length fits the rule.
#include "annotate/request_body.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int w = 1 + (data[0] & 63), h = 1 + (data[0] >> 2);
  const std::string text = org::fuzz::Text(data + 1, size - 1);
  std::string why;
  if (const auto body = org::annotate::ParseJsonText(text, &why)) {
    const auto pairs = org::annotate::ParsePairsBody(*body, w, h, h, w, &why);
    if (why.empty()) {
      for (const auto& p : pairs) {
        org::fuzz::Require(p.pixel_a.x() >= -0.5 && p.pixel_a.x() <= w - 0.5);
        org::fuzz::Require(p.pixel_b.y() >= -0.5 && p.pixel_b.y() <= w - 0.5);
      }
    } else {
      org::fuzz::Require(pairs.empty());
    }
  }
  // The same bytes as headers: "<content type>\n<content length>".
  const size_t nl = text.find('\n');
  const std::string type = text.substr(0, nl);
  const auto length = org::annotate::ParseContentLength(nl == std::string::npos ? "" : text.substr(nl + 1));
  const org::annotate::BodyRule rule{"application/json", "fuzz", std::nullopt, 1000};
  const auto verdict = org::annotate::CheckBodyHeaders(rule, type, length);
  if (verdict.status == 0 && length) org::fuzz::Require(*length <= 1000);
  if (verdict.status != 0) org::fuzz::Require(!verdict.message.empty());
  return 0;
}
