#include "capture/kobuki_messages.h"

#include <gtest/gtest.h>

#include "capture/kobuki_protocol.h"

namespace org::kobuki {
namespace {

TEST(KobukiMessages, BasicSensorDataRoundTrip) {
  BasicSensorData b;
  b.time_stamp_ms = 65535;
  b.bumper = 2;
  b.wheel_drop = 1;
  b.cliff = 4;
  b.left_encoder = 0xBEEF;
  b.right_encoder = 1;
  b.left_pwm = -12;
  b.right_pwm = 99;
  b.buttons = 1;
  b.charger = 6;
  b.battery_decivolt = 155;
  b.over_current = 3;
  const auto bytes = EncodeBasicSensorData(b);
  ASSERT_EQ(bytes.size(), 17u);
  EXPECT_EQ(bytes[1], 15);
  // Little-endian: time stamp low byte first, left encoder at data offset 5.
  EXPECT_EQ(bytes[2], 0xFF);
  EXPECT_EQ(bytes[2 + 5], 0xEF);
  EXPECT_EQ(bytes[2 + 6], 0xBE);
  const Feedback fb = DecodeFeedback(bytes);
  ASSERT_TRUE(fb.basic);
  EXPECT_EQ(*fb.basic, b);
  EXPECT_NEAR(fb.basic->BatteryVolts(), 15.5, 1e-12);
}

TEST(KobukiMessages, InertialVersionsAndId) {
  std::vector<uint8_t> p = EncodeInertialData({-17999, -300});
  for (const auto& part : {EncodeVersion(kHardwareVersion, {1, 0, 4}), EncodeVersion(kFirmwareVersion, {1, 2, 0}),
                           EncodeUniqueDeviceId({1, 2, 0xDEADBEEF})}) {
    p.insert(p.end(), part.begin(), part.end());
  }
  const Feedback fb = DecodeFeedback(p);
  ASSERT_TRUE(fb.inertial && fb.hardware_version && fb.firmware_version && fb.unique_id);
  EXPECT_EQ(fb.inertial->angle_centideg, -17999);
  EXPECT_EQ(fb.inertial->angle_rate_centideg, -300);
  EXPECT_EQ(fb.hardware_version->ToString(), "1.0.4");
  EXPECT_EQ(fb.firmware_version->ToString(), "1.2.0");
  EXPECT_EQ(fb.unique_id->ToString(), "00000001-00000002-DEADBEEF");
  EXPECT_EQ(fb.bad_sub_payloads, 0);
}

TEST(KobukiMessages, WrongLengthAndUnknownIdsCounted) {
  const std::vector<uint8_t> p{kBasicSensorData, 2, 0, 0, 99, 1, 7, kDockingIr, 3, 0, 0, 0};
  const Feedback fb = DecodeFeedback(p);
  EXPECT_FALSE(fb.basic);
  EXPECT_EQ(fb.bad_sub_payloads, 1);
  EXPECT_EQ(fb.unknown_sub_payloads, 1);
  EXPECT_EQ(fb.skipped_sub_payloads, 1);
}

TEST(KobukiMessages, CommandsRoundTrip) {
  auto p = EncodeBaseControl(-250, 0);
  const auto extra = EncodeRequestExtra(kRequestHardwareVersion | kRequestUniqueDeviceId);
  p.insert(p.end(), extra.begin(), extra.end());
  EXPECT_EQ(extra, (std::vector<uint8_t>{9, 2, 0x09, 0x00}));
  const Command c = DecodeCommand(p);
  ASSERT_TRUE(c.base_control && c.request_extra);
  EXPECT_EQ(c.base_control->first, -250);
  EXPECT_EQ(*c.request_extra, 0x09);
  EXPECT_TRUE(SubPayloadsWellFormed(p));
}

}  // namespace
}  // namespace org::kobuki
