#pragma once

// The subcommand groups of `org`, one Add*Commands per source folder (as
// COLMAP's exe/feature.cc, exe/sfm.cc). Each registers its subcommands on the
// root app with callbacks that parse nothing themselves: flags bind to the
// library's Options structs and the callback hands off to a Run*Impl of the
// library, which is what the tests call.

#include <CLI/CLI.hpp>

namespace org::apps {

void AddDatasetCommands(CLI::App& root);   // org dataset info|check
void AddSimCommands(CLI::App& root);       // org sim dataset|calib-...
void AddDetectCommands(CLI::App& root);    // org train, org detect, org bench
void AddEvalCommands(CLI::App& root);      // org eval
void AddCalibCommands(CLI::App& root);     // org calib intrinsics|target-pdf|odom-camera|ground|check|show
void AddCaptureCommands(CLI::App& root);   // org record, org devices
void AddAnnotateCommands(CLI::App& root);  // org annotate labels|ground-pairs|import|stats
void AddImportCommands(CLI::App& root);    // org import rosbag

// Calib is built by two groups of concepts; both add to the `calib` subcommand.
void AddCalibIntrinsicsCommands(CLI::App& calib);  // intrinsics, target-pdf
void AddCalibRigCommands(CLI::App& calib);         // odom-camera, ground

}  // namespace org::apps
