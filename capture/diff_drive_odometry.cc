#include "capture/diff_drive_odometry.h"

#include <cmath>

namespace org {

bool DiffDriveOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(meters_per_tick_left > 0) || !(meters_per_tick_right > 0)) return fail("meters_per_tick must be > 0");
  if (!(wheel_base > 0)) return fail("wheel_base must be > 0");
  if (!(radians_per_tick > 0)) return fail("radians_per_tick must be > 0");
  if (!(max_wheel_speed > 0)) return fail("max_wheel_speed must be > 0");
  return true;
}

DiffDriveOptions DiffDriveOptions::FromWheelParams(const WheelOdometryParams& params) {
  DiffDriveOptions o;
  o.meters_per_tick_left = params.wheel_radius_left * kRadiansPerTick;
  o.meters_per_tick_right = params.wheel_radius_right * kRadiansPerTick;
  o.wheel_base = params.wheel_base;
  return o;
}

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

double GyroDelta(int16_t from, int16_t to) {
  int d = static_cast<int>(to) - static_cast<int>(from);
  // The firmware reports (-180, 180] deg; a step never turns half a circle.
  while (d > 18000) d -= 36000;
  while (d <= -18000) d += 36000;
  return d * 0.01 * M_PI / 180.0;
}

DiffDriveOdometry::DiffDriveOdometry(DiffDriveOptions options) : options_(options) {}

bool DiffDriveOdometry::Update(double time, const kobuki::BasicSensorData& basic,
                               const std::optional<kobuki::InertialData>& inertial) {
  const std::optional<int16_t> gyro =
      inertial ? std::optional<int16_t>(inertial->angle_centideg) : std::nullopt;
  if (!initialized_) {
    initialized_ = true;
    last_left_ = basic.left_encoder;
    last_right_ = basic.right_encoder;
    last_gyro_ = gyro;
    state_.time = time;
    return true;
  }
  const double dt = time - state_.time;
  const int dl_ticks = static_cast<int16_t>(static_cast<uint16_t>(basic.left_encoder - last_left_));
  const int dr_ticks = static_cast<int16_t>(static_cast<uint16_t>(basic.right_encoder - last_right_));
  auto reanchor = [&] {
    last_left_ = basic.left_encoder;
    last_right_ = basic.right_encoder;
    last_gyro_ = gyro;
  };
  if (!(dt > 0)) {
    ++counters_.non_increasing_time;
    reanchor();
    return false;
  }
  const double dl = dl_ticks * options_.meters_per_tick_left;
  const double dr = dr_ticks * options_.meters_per_tick_right;
  // Allow 20 ms of slack so a packet arriving early is not a "jump".
  const double max_step = options_.max_wheel_speed * (dt + 0.02);
  if (std::abs(dl) > max_step || std::abs(dr) > max_step) {
    ++counters_.tick_jumps;
    reanchor();
    state_.time = time;
    return false;
  }
  double dtheta = (dr - dl) / options_.wheel_base;
  if (options_.heading_source == HeadingSource::kGyro && gyro && last_gyro_) dtheta = GyroDelta(*last_gyro_, *gyro);
  const double d = 0.5 * (dl + dr);
  const double half = 0.5 * dtheta;
  const double chord = std::abs(half) < 1e-9 ? d : d * std::sin(half) / half;
  state_.x += chord * std::cos(state_.yaw + half);
  state_.y += chord * std::sin(state_.yaw + half);
  state_.yaw += dtheta;
  state_.v = d / dt;
  state_.w = dtheta / dt;
  state_.distance += std::abs(d);
  state_.wheel_left_rad += dl_ticks * options_.radians_per_tick;
  state_.wheel_right_rad += dr_ticks * options_.radians_per_tick;
  state_.time = time;
  ++counters_.updates;
  reanchor();
  return true;
}

}  // namespace org
