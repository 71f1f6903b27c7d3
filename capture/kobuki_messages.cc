#include "capture/kobuki_messages.h"

#include <cstdio>

namespace org::kobuki {
namespace {

uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t U32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
void PutU16(std::vector<uint8_t>* out, uint16_t v) {
  out->push_back(static_cast<uint8_t>(v & 0xFF));
  out->push_back(static_cast<uint8_t>(v >> 8));
}
void PutU32(std::vector<uint8_t>* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>((v >> (8 * i)) & 0xFF));
}

VersionInfo DecodeVersion(const uint8_t* p) { return VersionInfo{p[2], p[1], p[0]}; }

}  // namespace

std::string VersionInfo::ToString() const {
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}

std::string UniqueDeviceId::ToString() const {
  char text[40];
  std::snprintf(text, sizeof(text), "%08X-%08X-%08X", udid0, udid1, udid2);
  return text;
}

Feedback DecodeFeedback(std::span<const uint8_t> payload) {
  Feedback fb;
  size_t i = 0;
  while (i + 2 <= payload.size()) {
    const uint8_t id = payload[i];
    const size_t len = payload[i + 1];
    if (i + 2 + len > payload.size()) {
      ++fb.bad_sub_payloads;
      break;
    }
    const uint8_t* d = payload.data() + i + 2;
    switch (id) {
      case kBasicSensorData:
        if (len != 15) {
          ++fb.bad_sub_payloads;
          break;
        }
        fb.basic = BasicSensorData{U16(d),      d[2], d[3], d[4], U16(d + 5), U16(d + 7),
                                   static_cast<int8_t>(d[9]), static_cast<int8_t>(d[10]),
                                   d[11],       d[12], d[13], d[14]};
        break;
      case kInertialSensor:
        if (len != 7) {
          ++fb.bad_sub_payloads;
          break;
        }
        fb.inertial = InertialData{static_cast<int16_t>(U16(d)), static_cast<int16_t>(U16(d + 2))};
        break;
      case kHardwareVersion:
      case kFirmwareVersion:
        if (len != 4) {
          ++fb.bad_sub_payloads;
          break;
        }
        (id == kHardwareVersion ? fb.hardware_version : fb.firmware_version) = DecodeVersion(d);
        break;
      case kUniqueDeviceId:
        if (len != 12) {
          ++fb.bad_sub_payloads;
          break;
        }
        fb.unique_id = UniqueDeviceId{U32(d), U32(d + 4), U32(d + 8)};
        break;
      case kDockingIr:
      case kCliffSensor:
      case kCurrent:
      case kRawGyro:
      case kGeneralPurposeInput:
      case kControllerInfo:
        ++fb.skipped_sub_payloads;
        break;
      default:
        ++fb.unknown_sub_payloads;
        break;
    }
    i += 2 + len;
  }
  if (i < payload.size() && i + 2 > payload.size()) ++fb.bad_sub_payloads;  // dangling byte
  return fb;
}

std::vector<uint8_t> EncodeBasicSensorData(const BasicSensorData& s) {
  std::vector<uint8_t> out{kBasicSensorData, 15};
  PutU16(&out, s.time_stamp_ms);
  out.push_back(s.bumper);
  out.push_back(s.wheel_drop);
  out.push_back(s.cliff);
  PutU16(&out, s.left_encoder);
  PutU16(&out, s.right_encoder);
  out.push_back(static_cast<uint8_t>(s.left_pwm));
  out.push_back(static_cast<uint8_t>(s.right_pwm));
  out.push_back(s.buttons);
  out.push_back(s.charger);
  out.push_back(s.battery_decivolt);
  out.push_back(s.over_current);
  return out;
}

std::vector<uint8_t> EncodeInertialData(const InertialData& data) {
  std::vector<uint8_t> out{kInertialSensor, 7};
  PutU16(&out, static_cast<uint16_t>(data.angle_centideg));
  PutU16(&out, static_cast<uint16_t>(data.angle_rate_centideg));
  out.insert(out.end(), {0, 0, 0});
  return out;
}

std::vector<uint8_t> EncodeVersion(FeedbackId id, const VersionInfo& v) {
  return {static_cast<uint8_t>(id), 4, v.patch, v.minor, v.major, 0};
}

std::vector<uint8_t> EncodeUniqueDeviceId(const UniqueDeviceId& id) {
  std::vector<uint8_t> out{kUniqueDeviceId, 12};
  PutU32(&out, id.udid0);
  PutU32(&out, id.udid1);
  PutU32(&out, id.udid2);
  return out;
}

std::vector<uint8_t> EncodeBaseControl(int16_t speed_mm_s, int16_t radius_mm) {
  std::vector<uint8_t> out{kCmdBaseControl, 4};
  PutU16(&out, static_cast<uint16_t>(speed_mm_s));
  PutU16(&out, static_cast<uint16_t>(radius_mm));
  return out;
}

std::vector<uint8_t> EncodeRequestExtra(uint16_t flags) {
  std::vector<uint8_t> out{kCmdRequestExtra, 2};
  PutU16(&out, flags);
  return out;
}

Command DecodeCommand(std::span<const uint8_t> payload) {
  Command cmd;
  size_t i = 0;
  while (i + 2 <= payload.size()) {
    const uint8_t id = payload[i];
    const size_t len = payload[i + 1];
    if (i + 2 + len > payload.size()) break;
    const uint8_t* d = payload.data() + i + 2;
    if (id == kCmdBaseControl && len == 4) {
      cmd.base_control = std::make_pair(static_cast<int16_t>(U16(d)), static_cast<int16_t>(U16(d + 2)));
    } else if (id == kCmdRequestExtra && len == 2) {
      cmd.request_extra = U16(d);
    }
    i += 2 + len;
  }
  return cmd;
}

}  // namespace org::kobuki
