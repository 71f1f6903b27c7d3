#pragma once

// The optional per-frame wheel-angle file of a recording (an extension of
// formats.md s.2): the wheels' own rotation at each image's time, from which
// `org calib odom-camera` estimates the wheel radii and base
// (calib/wheel_odometry.h). Written by `org record` (Kobuki encoder ticks
// times radians per tick) and by `org sim calib-odom`.
//
//   ROOT/odometry/<split>/<scene>/<scene>_<seq>_wheels.txt
//   one line per image, in image order: frame name, time (s), left and right
//   wheel angle (rad, cumulative, unwrapped); '#' starts a comment line.

#include <filesystem>
#include <string>
#include <vector>

#include "capture/dataset/sequence.h"

namespace org {

struct WheelAngleRecord {
  std::string frame_name;
  double time = 0.0;        // s
  double left_rad = 0.0;    // cumulative left wheel angle
  double right_rad = 0.0;   // cumulative right wheel angle
};

// The header comment line the writers put first.
inline constexpr const char* kWheelAnglesHeader = "# frame time left_wheel_angle_rad right_wheel_angle_rad";

// Path of a sequence's wheel-angle file (may not exist): beside the
// odometry file, <scene>_<seq>_wheels.txt.
std::filesystem::path WheelAnglesPath(const SequencePaths& paths);
// Reads the file; errors name the file and line (column count, numbers,
// time going backwards). `lines`, if given, gets each record's line number.
std::vector<WheelAngleRecord> ReadWheelAnglesFile(const std::filesystem::path& path, std::vector<int>* lines = nullptr);
// One line of the file (no newline).
std::string WheelAnglesLine(const WheelAngleRecord& record);
// Writes the whole file atomically: `comment` (if any) as a first '#' line,
// the header, the records.
void WriteWheelAnglesFile(const std::filesystem::path& path, const std::vector<WheelAngleRecord>& records,
                          const std::string& comment = "");

}  // namespace org
