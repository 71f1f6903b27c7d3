#include "capture/kobuki_protocol.h"

#include <string>

namespace org::kobuki {

bool FrameParserOptions::Check(std::string* why) const {
  if (min_payload_length < 1 || min_payload_length > 255) {
    if (why) *why = "min_payload_length must be in [1, 255]";
    return false;
  }
  if (max_payload_length < min_payload_length || max_payload_length > 255) {
    if (why) *why = "max_payload_length must be in [min_payload_length, 255]";
    return false;
  }
  return true;
}

uint8_t FrameChecksum(uint8_t length, std::span<const uint8_t> payload) {
  uint8_t cs = length;
  for (uint8_t b : payload) cs ^= b;
  return cs;
}

std::vector<uint8_t> EncodeFrame(std::span<const uint8_t> payload) {
  std::vector<uint8_t> frame;
  const size_t n = payload.size() > 255 ? 255 : payload.size();
  frame.reserve(n + 4);
  frame.push_back(kHeader0);
  frame.push_back(kHeader1);
  frame.push_back(static_cast<uint8_t>(n));
  frame.insert(frame.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n));
  frame.push_back(FrameChecksum(static_cast<uint8_t>(n), payload.first(n)));
  return frame;
}

bool SubPayloadsWellFormed(std::span<const uint8_t> payload) {
  size_t i = 0;
  while (i < payload.size()) {
    if (i + 2 > payload.size()) return false;
    i += 2 + payload[i + 1];
  }
  return i == payload.size();
}

KobukiFrameParser::KobukiFrameParser(FrameParserOptions options) : options_(options) {}

void KobukiFrameParser::Reset() {
  buffer_.clear();
  start_ = 0;
}

void KobukiFrameParser::Compact() {
  if (start_ == 0) return;
  if (start_ >= buffer_.size()) {
    buffer_.clear();
  } else {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
  }
  start_ = 0;
}

std::vector<std::vector<uint8_t>> KobukiFrameParser::Feed(std::span<const uint8_t> bytes) {
  counters_.bytes_in += bytes.size();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  std::vector<std::vector<uint8_t>> out;
  while (ParseOne(&out)) {
  }
  Compact();
  return out;
}

bool KobukiFrameParser::ParseOne(std::vector<std::vector<uint8_t>>* out) {
  // 1. Find the two header bytes; everything before them is garbage.
  size_t i = start_;
  while (i < buffer_.size()) {
    if (buffer_[i] == kHeader0 && (i + 1 == buffer_.size() || buffer_[i + 1] == kHeader1)) break;
    ++i;
  }
  counters_.garbage_bytes += i - start_;
  start_ = i;
  if (buffer_.size() - start_ < 3) return false;  // need AA 55 LEN

  // 2. Length plausibility: a bad length byte means a false header.
  const int length = buffer_[start_ + 2];
  if (length < options_.min_payload_length || length > options_.max_payload_length) {
    ++counters_.bad_length;
    ++counters_.garbage_bytes;
    ++start_;  // drop the 0xAA only and rescan
    return true;
  }
  const size_t frame_size = 3 + static_cast<size_t>(length) + 1;
  if (buffer_.size() - start_ < frame_size) return false;  // wait for the rest

  // 3. Checksum; on failure rescan from the next byte (a real header may sit
  // inside this frame, e.g. after a truncated packet).
  const std::span<const uint8_t> payload(buffer_.data() + start_ + 3, static_cast<size_t>(length));
  const uint8_t cs = buffer_[start_ + frame_size - 1];
  if (FrameChecksum(static_cast<uint8_t>(length), payload) != cs) {
    ++counters_.checksum_errors;
    ++counters_.garbage_bytes;
    ++start_;
    return true;
  }
  if (options_.check_sub_payload_structure && !SubPayloadsWellFormed(payload)) {
    ++counters_.bad_structure;
    ++counters_.garbage_bytes;
    ++start_;
    return true;
  }
  out->emplace_back(payload.begin(), payload.end());
  ++counters_.frames_ok;
  start_ += frame_size;
  return true;
}

}  // namespace org::kobuki
