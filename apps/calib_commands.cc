// org calib: the rig's calibration, written into calibration.yaml.

#include "apps/command_groups.h"

namespace org::apps {

void AddCalibCommands(CLI::App& root) {
  CLI::App* calib = root.add_subcommand("calib", "Calibrate a rig: camera intrinsics, odometry-camera extrinsics, ground plane");
  calib->require_subcommand(1);
  AddCalibIntrinsicsCommands(*calib);
  AddCalibRigCommands(*calib);
}

}  // namespace org::apps
