// libFuzzer target for the Kobuki frame parser and payload decoder.
// Built by scripts/fuzz-kobuki (clang++ -fsanitize=fuzzer,address,undefined),
// not by CMake's default build. The input is cut into reads whose sizes come
// from the input itself, so splits at every position are explored.
//
// Invariants checked (a violation traps):
//   - every payload delivered has a length in [min, max] and well-formed
//     sub-payloads, and re-encoding it and parsing again yields it unchanged;
//   - the parser never holds more than one maximal frame of bytes;
//   - counters add up: frames_ok equals the payloads delivered.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "capture/kobuki_messages.h"
#include "capture/kobuki_protocol.h"

namespace {
void Require(bool condition) {
  if (!condition) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace org::kobuki;
  if (size < 1) return 0;
  const size_t chunk = 1 + data[0] % 64;
  data += 1;
  size -= 1;
  KobukiFrameParser parser;
  uint64_t delivered = 0;
  for (size_t i = 0; i < size; i += chunk) {
    const size_t n = i + chunk <= size ? chunk : size - i;
    for (const auto& payload : parser.Feed({data + i, n})) {
      ++delivered;
      Require(payload.size() >= 2 && payload.size() <= 255);
      Require(SubPayloadsWellFormed(payload));
      const Feedback fb = DecodeFeedback(payload);
      Require(fb.bad_sub_payloads >= 0);
      KobukiFrameParser again;
      const auto round = again.Feed(EncodeFrame(payload));
      Require(round.size() == 1 && round[0] == payload);
    }
    Require(parser.buffered() <= 3 + 255 + 1);
  }
  Require(parser.counters().frames_ok == delivered);
  Require(parser.counters().bytes_in == size);
  (void)DecodeCommand({data, size});
  return 0;
}
