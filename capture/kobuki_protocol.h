#pragma once

// Framing of the Kobuki serial protocol (yujinrobot's protocol specification).
//
// Every packet on the wire, in both directions, is
//
//   0xAA 0x55 LEN payload[LEN] CS,     CS = LEN ^ payload[0] ^ ... ^ payload[LEN-1]
//
// and the payload is a run of sub-payloads `id len data[len]` (little-endian
// fields). The base streams one feedback packet every 20 ms (50 Hz).
//
// KobukiFrameParser turns an arbitrary byte stream (reads of any size, split
// anywhere) into checked payloads. Unlike the reference driver it does not
// skip a whole frame after a checksum failure: it drops only the first header
// byte and scans again, so a real header sitting inside a corrupted or
// truncated frame is found. Every rejected byte or frame is counted. The
// parser depends on the standard library only (so the fuzzer builds it alone).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace org::kobuki {

inline constexpr uint8_t kHeader0 = 0xAA;
inline constexpr uint8_t kHeader1 = 0x55;

struct FrameParserOptions {
  // Smallest plausible payload: one sub-payload header (id, len).
  int min_payload_length = 2;
  // Largest payload accepted (the length byte allows 255; the base sends
  // about 70-120 bytes with every optional sub-payload on).
  int max_payload_length = 255;
  // Reject frames whose sub-payload lengths do not add up to LEN exactly.
  bool check_sub_payload_structure = true;

  bool Check(std::string* why) const;
};

// What the parser rejected, for the manifest and the status line.
struct FrameParserCounters {
  uint64_t bytes_in = 0;            // every byte fed
  uint64_t frames_ok = 0;           // payloads delivered
  uint64_t garbage_bytes = 0;       // bytes skipped while looking for a header
  uint64_t checksum_errors = 0;     // header and length fine, checksum wrong
  uint64_t bad_length = 0;          // length byte outside [min, max]
  uint64_t bad_structure = 0;       // checksum fine, sub-payloads do not add up
};

class KobukiFrameParser {
 public:
  explicit KobukiFrameParser(FrameParserOptions options = {});

  // Appends bytes and returns every complete, checked payload found, in order.
  std::vector<std::vector<uint8_t>> Feed(std::span<const uint8_t> bytes);
  // Bytes held waiting for the rest of a frame.
  size_t buffered() const { return buffer_.size() - start_; }
  // Forgets buffered bytes (after a reconnect); counters are kept.
  void Reset();

  const FrameParserCounters& counters() const { return counters_; }

 private:
  // Tries to cut one frame at start_; returns false when more bytes are needed.
  bool ParseOne(std::vector<std::vector<uint8_t>>* out);
  void Compact();

  FrameParserOptions options_;
  FrameParserCounters counters_;
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;
};

// Checksum of a frame body: XOR of the length byte and the payload.
uint8_t FrameChecksum(uint8_t length, std::span<const uint8_t> payload);
// Wraps a payload (<= 255 bytes) into AA 55 LEN payload CS.
std::vector<uint8_t> EncodeFrame(std::span<const uint8_t> payload);
// True if the payload's sub-payloads (id, len, data) add up to its length.
bool SubPayloadsWellFormed(std::span<const uint8_t> payload);

}  // namespace org::kobuki
