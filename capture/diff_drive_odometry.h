#pragma once

// Differential-drive odometry of a Kobuki base from its wheel encoders (and
// optionally its gyro).
//
// Encoders are u16 tick counters that wrap at 65536; between two packets the
// wheel moved dl = mL * int16(left - left_prev) (likewise right), so any
// motion under 32767 ticks (2.8 m) per packet unwraps exactly. With
// d = (dl + dr) / 2 and dtheta = (dr - dl) / b (b the wheel base), the base
// moved along an arc: the chord has length d * sin(dtheta/2) / (dtheta/2)
// and points at yaw + dtheta/2, which is exact for constant wheel speeds.
// In gyro mode dtheta is the change of the inertial heading (0.01 deg,
// unwrapped to the shortest arc) instead of the encoder difference.
//
// Defaults are Kobuki's: 0.000085292090 m per tick (wheel radius 0.035 m,
// 2578.33 ticks per turn), wheel base 0.230 m; the calibration bundle's
// `odometry:` section overrides them (FromWheelParams).

#include <cstdint>
#include <optional>
#include <string>

#include "capture/kobuki_messages.h"
#include "core/calibration_bundle.h"

namespace org {

enum class HeadingSource { kEncoders, kGyro };

struct DiffDriveOptions {
  // Metres of wheel travel per encoder tick.
  double meters_per_tick_left = 0.000085292090;
  double meters_per_tick_right = 0.000085292090;
  // Distance between the wheel contact points (m).
  double wheel_base = 0.230;
  // Wheel rotation per encoder tick (rad), for PlanarState's wheel angles.
  double radians_per_tick = kRadiansPerTick;
  // Where the heading comes from.
  HeadingSource heading_source = HeadingSource::kEncoders;
  // A wheel faster than this (m/s) between two packets is a tick jump: the
  // step is rejected (counted) and the encoders are re-anchored.
  double max_wheel_speed = 2.0;

  bool Check(std::string* why) const;
  // Kobuki's radians per tick (2 pi / 2578.33).
  static constexpr double kRadiansPerTick = 0.002436916871363930;
  static DiffDriveOptions FromWheelParams(const WheelOdometryParams& params);
};

// The base's planar state in the odometry frame.
struct PlanarState {
  double time = 0.0;  // s (host clock)
  double x = 0.0, y = 0.0, yaw = 0.0;  // m, m, rad (unwrapped)
  double v = 0.0, w = 0.0;  // m/s, rad/s (last step)
  double distance = 0.0;    // m travelled (path length)
  // The wheels' own cumulative rotation (rad, unwrapped encoder ticks times
  // radians_per_tick, 0 at the first packet): the input of the wheel
  // calibration (capture/dataset/wheel_angles.h), independent of the wheel
  // constants the pose was integrated with.
  double wheel_left_rad = 0.0, wheel_right_rad = 0.0;
};

struct OdometryCounters {
  uint64_t updates = 0;
  uint64_t tick_jumps = 0;      // implausible steps rejected
  uint64_t non_increasing_time = 0;
};

class DiffDriveOdometry {
 public:
  explicit DiffDriveOdometry(DiffDriveOptions options = {});

  // Integrates one packet at host time `time`. Returns false if the step was
  // rejected (tick jump or time not increasing); the state then stays put and
  // the next packet is measured from this one.
  bool Update(double time, const kobuki::BasicSensorData& basic, const std::optional<kobuki::InertialData>& inertial);
  const PlanarState& state() const { return state_; }
  const OdometryCounters& counters() const { return counters_; }
  bool initialized() const { return initialized_; }

 private:
  DiffDriveOptions options_;
  PlanarState state_;
  OdometryCounters counters_;
  bool initialized_ = false;
  uint16_t last_left_ = 0, last_right_ = 0;
  std::optional<int16_t> last_gyro_;
};

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);
// The shortest signed change between two gyro readings (0.01 deg units), rad.
double GyroDelta(int16_t from, int16_t to);

}  // namespace org
