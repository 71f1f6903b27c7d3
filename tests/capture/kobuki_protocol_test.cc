#include "capture/kobuki_protocol.h"

#include <random>

#include <gtest/gtest.h>

#include "capture/kobuki_messages.h"

namespace org::kobuki {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes SamplePayload(uint16_t stamp) {
  BasicSensorData b;
  b.time_stamp_ms = stamp;
  b.left_encoder = 1234;
  b.right_encoder = 65530;
  b.battery_decivolt = 160;
  Bytes p = EncodeBasicSensorData(b);
  const Bytes in = EncodeInertialData({-4500, 120});
  p.insert(p.end(), in.begin(), in.end());
  return p;
}

Bytes Concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

TEST(KobukiFrame, EncodeMatchesSpec) {
  const Bytes payload{0x01, 0x02, 0xAB, 0xCD};
  const Bytes frame = EncodeFrame(payload);
  ASSERT_EQ(frame.size(), 8u);
  EXPECT_EQ(frame[0], 0xAA);
  EXPECT_EQ(frame[1], 0x55);
  EXPECT_EQ(frame[2], 4);
  EXPECT_EQ(frame[7], 4 ^ 0x01 ^ 0x02 ^ 0xAB ^ 0xCD);
}

TEST(KobukiFrameParser, Nominal) {
  KobukiFrameParser parser;
  const Bytes stream = Concat({EncodeFrame(SamplePayload(1)), EncodeFrame(SamplePayload(2))});
  const auto payloads = parser.Feed(stream);
  ASSERT_EQ(payloads.size(), 2u);
  EXPECT_EQ(payloads[0], SamplePayload(1));
  EXPECT_EQ(payloads[1], SamplePayload(2));
  EXPECT_EQ(parser.counters().frames_ok, 2u);
  EXPECT_EQ(parser.counters().garbage_bytes, 0u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(KobukiFrameParser, SplitAcrossReadsAtEveryByte) {
  const Bytes stream = Concat({EncodeFrame(SamplePayload(7)), EncodeFrame(SamplePayload(8))});
  for (size_t cut = 0; cut <= stream.size(); ++cut) {
    KobukiFrameParser parser;
    auto a = parser.Feed({stream.data(), cut});
    auto b = parser.Feed({stream.data() + cut, stream.size() - cut});
    a.insert(a.end(), b.begin(), b.end());
    ASSERT_EQ(a.size(), 2u) << "cut at " << cut;
    EXPECT_EQ(a[1], SamplePayload(8));
  }
}

TEST(KobukiFrameParser, OneByteAtATime) {
  const Bytes stream = Concat({EncodeFrame(SamplePayload(3)), EncodeFrame(SamplePayload(4)), EncodeFrame(SamplePayload(5))});
  KobukiFrameParser parser;
  size_t n = 0;
  for (uint8_t byte : stream) n += parser.Feed({&byte, 1}).size();
  EXPECT_EQ(n, 3u);
}

TEST(KobukiFrameParser, GarbageBetweenPackets) {
  const Bytes garbage{0x00, 0xAA, 0x13, 0x55, 0xAA, 0xAA, 0x42, 0xFF};
  const Bytes stream = Concat({garbage, EncodeFrame(SamplePayload(1)), garbage, EncodeFrame(SamplePayload(2)), garbage});
  KobukiFrameParser parser;
  const auto payloads = parser.Feed(stream);
  ASSERT_EQ(payloads.size(), 2u);
  EXPECT_EQ(payloads[1], SamplePayload(2));
  // The trailing garbage (a lone 0xAA ... could start a header) is held or skipped, never delivered.
  EXPECT_GE(parser.counters().garbage_bytes, 2 * garbage.size());
}

TEST(KobukiFrameParser, BadChecksumWithRealHeaderInside) {
  // A frame whose tail was lost: its length claims bytes that are in fact the
  // next, intact frame. The reference driver would throw both away.
  Bytes broken = EncodeFrame(SamplePayload(1));
  broken.resize(10);  // truncated after 7 payload bytes
  const Bytes stream = Concat({broken, EncodeFrame(SamplePayload(2)), EncodeFrame(SamplePayload(3))});
  KobukiFrameParser parser;
  const auto payloads = parser.Feed(stream);
  ASSERT_EQ(payloads.size(), 2u);
  EXPECT_EQ(payloads[0], SamplePayload(2));
  EXPECT_EQ(payloads[1], SamplePayload(3));
  EXPECT_GE(parser.counters().checksum_errors, 1u);
}

TEST(KobukiFrameParser, CorruptedByteIsRejectedAndCounted) {
  Bytes bad = EncodeFrame(SamplePayload(1));
  bad[8] ^= 0x10;
  const Bytes stream = Concat({bad, EncodeFrame(SamplePayload(2))});
  KobukiFrameParser parser;
  const auto payloads = parser.Feed(stream);
  ASSERT_EQ(payloads.size(), 1u);
  EXPECT_EQ(payloads[0], SamplePayload(2));
  EXPECT_EQ(parser.counters().checksum_errors, 1u);
}

TEST(KobukiFrameParser, TruncatedAtEndWaitsForMore) {
  const Bytes frame = EncodeFrame(SamplePayload(9));
  KobukiFrameParser parser;
  EXPECT_TRUE(parser.Feed({frame.data(), frame.size() - 1}).empty());
  EXPECT_EQ(parser.buffered(), frame.size() - 1);
  EXPECT_EQ(parser.Feed({frame.data() + frame.size() - 1, 1}).size(), 1u);
}

TEST(KobukiFrameParser, BadLengthAndStructureRejected) {
  // Length 1 is below the minimum; a frame with a valid checksum but
  // sub-payload lengths that do not add up is also rejected.
  const Bytes tiny{0xAA, 0x55, 0x01, 0x07, 0x06};
  const Bytes misshapen = EncodeFrame(Bytes{0x01, 0x05, 0x00});
  const Bytes stream = Concat({tiny, misshapen, EncodeFrame(SamplePayload(4))});
  KobukiFrameParser parser;
  const auto payloads = parser.Feed(stream);
  ASSERT_EQ(payloads.size(), 1u);
  EXPECT_EQ(payloads[0], SamplePayload(4));
  EXPECT_EQ(parser.counters().bad_length, 1u);
  EXPECT_EQ(parser.counters().bad_structure, 1u);
}

TEST(KobukiFrameParser, RandomNoiseThenRecovers) {
  std::mt19937 rng(3);
  Bytes noise(5000);
  for (auto& b : noise) b = static_cast<uint8_t>(rng());
  KobukiFrameParser parser;
  parser.Feed(noise);
  // Whatever the noise left half-parsed, real frames come through afterwards
  // (at most the first may be eaten by a false header still waiting for bytes).
  Bytes stream;
  for (int i = 0; i < 20; ++i) {
    const Bytes f = EncodeFrame(SamplePayload(static_cast<uint16_t>(100 + i)));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  const auto payloads = parser.Feed(stream);
  EXPECT_GE(payloads.size(), 18u);
  EXPECT_EQ(payloads.back(), SamplePayload(119));
}

}  // namespace
}  // namespace org::kobuki
