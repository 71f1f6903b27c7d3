// libFuzzer target: the annotation server's request checks before routing
// (annotate/root_paths.h, annotate/request_gate.h): path resolution below a
// dataset root, the dot-segment filter, Host/Origin/Referer/Cookie parsing
// and the whole gate. Invariants: a resolved path is ROOT/<input> and lies
// lexically below ROOT with no ".." part; a path the dot filter passes has
// no ".." segment; the gate never lets a request without the token through.
#include <filesystem>

#include "annotate/request_gate.h"
#include "annotate/root_paths.h"
#include "tests/fuzz/fuzz_support.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path root = [] {
    const fs::path r = org::fuzz::ScratchFile(nullptr, 0, "unused").parent_path() / "root";
    fs::create_directories(r / "image" / "train");
    return fs::canonical(r);
  }();
  const std::string input = org::fuzz::Text(data, size);
  std::string why;
  if (const auto path = org::annotate::ResolveUnderRoot(root, input, &why)) {
    org::fuzz::Require(*path == root / input);
    const fs::path rel = path->lexically_normal().lexically_relative(root);
    org::fuzz::Require(!rel.empty() && *rel.begin() != "..");
    for (const auto& part : fs::path(input)) org::fuzz::Require(part != "..");
  } else {
    org::fuzz::Require(!why.empty());
  }
  if (!org::annotate::HasDotSegment(input)) {
    for (const auto& part : fs::path(input)) org::fuzz::Require(part != ".." && part != ".");
  }

  // Split the input into the headers of a request: method|host|origin|referer|cookie|token.
  std::vector<std::string> parts(6);
  size_t k = 0;
  for (char c : input) {
    if (c == '|' && k + 1 < parts.size()) ++k; else parts[k] += c;
  }
  const org::annotate::RequestGate gate(org::annotate::AllowedHosts(parts[1].substr(0, 20), {}), 8765,
                                        "0123456789abcdef0123456789abcdef");
  const org::annotate::GateRequest request{parts[0], parts[1], parts[2], parts[3], parts[4], parts[5]};
  const std::string verdict = gate.Check(request);
  const bool has_token = parts[5] == gate.token() || parts[4].find(gate.token()) != std::string::npos;
  if (!has_token) org::fuzz::Require(!verdict.empty());
  if (const auto hp = org::annotate::ParseHostHeader(parts[1])) {
    org::fuzz::Require(hp->port >= 1 && hp->port <= 65535 && !hp->host.empty());
  }
  org::annotate::OriginOfUrl(parts[3]);
  org::annotate::CookieValue(parts[4], "org_annotate_8765");
  return 0;
}
