#pragma once

// `org calib show B`: what a calibration bundle holds, in words.
//
// Per section of formats.md s.3 (camera, T_base_camera, ground, odometry):
// its values; which tool measured it, from which inputs and when (the
// provenance entry that tool wrote: provenance.intrinsics, .odom_camera,
// .ground); the 1 sigma of each parameter that entry recorded; and what is
// still assumed rather than measured: a camera height given by
// --camera-height (a tape measure), a ground plane derived from
// T_base_camera instead of measured, a normal chosen by the camera-looks-
// ahead prior (pairs without poses), nominal wheels. Missing sections are
// listed with the command that writes them; when both T_base_camera and
// ground are there, their agreement (calib/ground_cross_check.h).

#include <filesystem>
#include <string>

#include "core/calibration_bundle.h"

namespace org::calib {

std::string DescribeBundle(const CalibrationBundle& bundle, const std::filesystem::path& path);

// Reads the bundle (any sections) and describes it; what the command prints.
std::string RunCalibShowImpl(const std::filesystem::path& path);

}  // namespace org::calib
