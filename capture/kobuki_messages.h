#pragma once

// Contents of Kobuki packets (yujinrobot's protocol specification), decoded
// from and encoded to payload bytes. All fields little-endian.
//
// Feedback sub-payloads (base -> host), id: length
//   1 basic sensor data: 15   u16 time stamp (ms, wraps at 65536), u8 bumper,
//       u8 wheel drop, u8 cliff, u16 left encoder, u16 right encoder (ticks,
//       wrap at 65536), s8 left PWM, s8 right PWM, u8 button, u8 charger,
//       u8 battery (0.1 V), u8 over-current flags
//   4 inertial sensor: 7      s16 angle (0.01 deg), s16 angle rate
//       (0.01 deg/s), 3 unused bytes
//  10 hardware version: 4     u8 patch, u8 minor, u8 major, u8 unused
//  11 firmware version: 4     same layout
//  19 unique device id: 12    three u32
// Other ids (docking IR 3, cliff 5, current 6, raw gyro 13, GPIO 16,
// controller info 21) are counted and skipped.
//
// Commands (host -> base), id: length
//   1 base control: 4         s16 speed (mm/s), s16 radius (mm; 0 = straight)
//   9 request extra: 2        u16 flags: bit 0 hardware version, bit 1
//       firmware version, bit 3 unique device id

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace org::kobuki {

enum FeedbackId : uint8_t {
  kBasicSensorData = 1,
  kDockingIr = 3,
  kInertialSensor = 4,
  kCliffSensor = 5,
  kCurrent = 6,
  kHardwareVersion = 10,
  kFirmwareVersion = 11,
  kRawGyro = 13,
  kGeneralPurposeInput = 16,
  kUniqueDeviceId = 19,
  kControllerInfo = 21,
};

enum CommandId : uint8_t {
  kCmdBaseControl = 1,
  kCmdRequestExtra = 9,
};

inline constexpr uint16_t kRequestHardwareVersion = 1u << 0;
inline constexpr uint16_t kRequestFirmwareVersion = 1u << 1;
inline constexpr uint16_t kRequestUniqueDeviceId = 1u << 3;

struct BasicSensorData {
  uint16_t time_stamp_ms = 0;
  uint8_t bumper = 0;
  uint8_t wheel_drop = 0;
  uint8_t cliff = 0;
  uint16_t left_encoder = 0;
  uint16_t right_encoder = 0;
  int8_t left_pwm = 0;
  int8_t right_pwm = 0;
  uint8_t buttons = 0;
  uint8_t charger = 0;
  uint8_t battery_decivolt = 0;
  uint8_t over_current = 0;

  double BatteryVolts() const { return battery_decivolt * 0.1; }
  bool operator==(const BasicSensorData&) const = default;
};

struct InertialData {
  int16_t angle_centideg = 0;       // heading, 0.01 deg
  int16_t angle_rate_centideg = 0;  // 0.01 deg/s
  bool operator==(const InertialData&) const = default;
};

struct VersionInfo {
  uint8_t major = 0, minor = 0, patch = 0;
  std::string ToString() const;
  bool operator==(const VersionInfo&) const = default;
};

struct UniqueDeviceId {
  uint32_t udid0 = 0, udid1 = 0, udid2 = 0;
  std::string ToString() const;  // "udid0-udid1-udid2" in hex
  bool operator==(const UniqueDeviceId&) const = default;
};

// One decoded feedback packet: each sub-payload it carried.
struct Feedback {
  std::optional<BasicSensorData> basic;
  std::optional<InertialData> inertial;
  std::optional<VersionInfo> hardware_version;
  std::optional<VersionInfo> firmware_version;
  std::optional<UniqueDeviceId> unique_id;
  int unknown_sub_payloads = 0;     // ids not listed above
  int skipped_sub_payloads = 0;     // known ids this driver does not use
  int bad_sub_payloads = 0;         // known id, wrong length (skipped)
};

// Decodes a checked payload (from KobukiFrameParser). Never throws: a
// malformed sub-payload is counted in bad_sub_payloads and skipped.
Feedback DecodeFeedback(std::span<const uint8_t> payload);

// Sub-payload encoders (used by the simulator and the tests), each returning
// `id len data`.
std::vector<uint8_t> EncodeBasicSensorData(const BasicSensorData& data);
std::vector<uint8_t> EncodeInertialData(const InertialData& data);
std::vector<uint8_t> EncodeVersion(FeedbackId id, const VersionInfo& version);
std::vector<uint8_t> EncodeUniqueDeviceId(const UniqueDeviceId& id);

// Command payloads (wrap with EncodeFrame before sending).
std::vector<uint8_t> EncodeBaseControl(int16_t speed_mm_s, int16_t radius_mm);
std::vector<uint8_t> EncodeRequestExtra(uint16_t flags);

// A decoded command (for the simulator).
struct Command {
  std::optional<std::pair<int16_t, int16_t>> base_control;  // speed, radius
  std::optional<uint16_t> request_extra;
};
Command DecodeCommand(std::span<const uint8_t> payload);

}  // namespace org::kobuki
