// org calib odom-camera | ground: where the camera sits on the robot, the
// wheel odometry, and the floor plane. Flags bind to calib/rig_calibration.h's
// options; the callbacks hand off to its Run*Impl.

#include <cstdio>
#include <memory>

#include "apps/command_groups.h"
#include "calib/rig_calibration.h"
#include "core/logging.h"

namespace org::apps {

namespace {

void AddOdomCameraCommand(CLI::App& calib) {
  auto options = std::make_shared<calib::CalibOdomCameraOptions>();
  auto height = std::make_shared<double>(0.0);
  CLI::App* cmd = calib.add_subcommand(
      "odom-camera",
      "Calibrate T_base_camera (where the camera sits on the robot) from a recording of the robot\n"
      "driving with turns in view of a fixed target (Kalibr target.yaml). Per frame: target detection\n"
      "and PnP with the bundle's intrinsics; motion pairs with enough rotation or translation (the\n"
      "summary says why pairs were dropped); closed-form planar hand-eye (roll and pitch from the\n"
      "rotation axes of the camera motions, then yaw, x, y - and the wheel radii and base when the\n"
      "recording has odometry/<split>/<scene>/<scene>_<seq>_wheels.txt, as `org record` writes it -\n"
      "by linear least squares with trimming of outliers); then a joint Ceres refinement over all\n"
      "frames with a robust loss, each residual group's noise re-estimated from its own residuals.\n"
      "The camera height is NOT observable from planar motion: it is --camera-height, else the\n"
      "bundle's ground.distance (measure it with `org calib ground`); a bundle with neither needs\n"
      "--camera-height. Needs only the bundle's camera section. Reports residuals and 1-sigma\n"
      "of every parameter, warns when the motion cannot determine the answer (no turns, one turning\n"
      "direction, little rotation; a wheel base known worse than --max-wheel-base-sigma: spin in\n"
      "place a few whole turns while recording). Writes T_base_camera (and odometry) into\n"
      "calibration.yaml with a provenance entry, other sections kept (a ground plane measured by\n"
      "`org calib ground` is kept and cross-checked, otherwise the ground is derived from\n"
      "T_base_camera); a drive top view in odom_camera_report/. Nothing is written on an error.");
  cmd->add_option("sequence", options->sequence,
                  "The recording: ORG dataset root with one sequence, or ROOT/image/<split>/<scene>/<seq>")
      ->required();
  cmd->add_option("-c,--calib", options->calibration, "calibration.yaml to read (intrinsics) and update")->required();
  cmd->add_option("-t,--target", options->target, "Kalibr target.yaml of the fixed target")->required();
  cmd->add_option("--camera-height", *height,
                  "Camera height above the floor (m); default: the bundle's ground.distance");
  cmd->add_option("--report", options->report_dir,
                  "Folder for the report (default: odom_camera_report/ next to calibration.yaml)");
  cmd->add_option("--min-corners", options->min_corners, "Ignore frames with fewer target corners")
      ->capture_default_str();
  cmd->add_option("--max-pnp-rms", options->max_pnp_rms_px, "Ignore frames whose PnP RMS exceeds this (px)")
      ->capture_default_str();
  cmd->add_option("--pair-min-rotation", options->pairs.min_rotation_deg,
                  "A motion pair ends once the base turned this much (deg)")
      ->capture_default_str();
  cmd->add_option("--pair-min-translation", options->pairs.min_translation_m,
                  "... or moved this far (m)")
      ->capture_default_str();
  cmd->add_option("--pair-max-gap", options->pairs.max_frame_gap, "Longest motion pair (frames)")
      ->capture_default_str();
  cmd->add_option("--trim-k", options->init.trim_k, "Closed form: trim pairs beyond k robust sigmas")
      ->capture_default_str();
  cmd->add_flag("!--no-wheels", options->init.estimate_wheels,
                "Do not estimate wheel radii and base even when the recording has wheel angles");
  cmd->add_option("--pixel-sigma", options->refine.pixel_sigma,
                  "Refinement: assumed corner noise (px). The --*-sigma options set the shape of each residual\n"
                  "group's noise; the refinement rescales each group (corners; odometry along, across,\n"
                  "rotation) to the robust scale of its residuals (--noise-rounds) and reports the factors")
      ->capture_default_str();
  cmd->add_option("--noise-rounds", options->refine.noise_rounds,
                  "Refinement: at most this many re-solves with each group's sigma re-estimated from its\n"
                  "residuals (0: keep the assumed sigmas; the parameter sigmas then scale by chi^2/dof)")
      ->capture_default_str();
  cmd->add_option("--max-wheel-base-sigma", options->max_wheel_base_sigma,
                  "Warn when the wheel base's 1 sigma exceeds this fraction of it")
      ->capture_default_str();
  cmd->add_option("--odom-sigma-translation", options->refine.odom_sigma_translation_rel,
                  "Refinement: odometry translation noise, fraction of the step")
      ->capture_default_str();
  cmd->add_option("--odom-sigma-lateral", options->refine.odom_sigma_lateral_rel,
                  "Refinement: sideways odometry noise, fraction of the step (a wheeled base barely slips\n"
                  "sideways; raise it for a base that skids, e.g. on a slippery floor)")
      ->capture_default_str();
  cmd->add_option("--odom-sigma-lateral-floor", options->refine.odom_sigma_lateral_m,
                  "Refinement: sideways odometry noise per frame step, independent of its length (m)")
      ->capture_default_str();
  cmd->add_option("--odom-sigma-rotation", options->refine.odom_sigma_rotation_rad,
                  "Refinement: odometry rotation noise per step (rad)")
      ->capture_default_str();
  cmd->add_flag("--wheel-noise-in-angles", options->refine.wheel_rotation_in_wheel_units,
                "Refinement: weigh the wheels' rotation residual in wheel-angle units (when the wheels'\n"
                "rotation noise per frame is large against the rotation per frame, e.g. a drive without\n"
                "spins in place; it removes the wheel base's errors-in-variables bias then)");
  cmd->add_option("--max-iterations", options->refine.max_iterations, "Refinement: Ceres iterations")
      ->capture_default_str();
  cmd->add_option("--decimate", options->aprilgrid.quad_decimate, "AprilGrid: quad detection decimation")
      ->capture_default_str();
  cmd->add_flag("--dry-run", options->dry_run, "Compute and report, write nothing");
  cmd->callback([options, height, cmd] {
    options->refine.estimate_wheels = options->init.estimate_wheels;
    if (cmd->count("--camera-height") > 0) options->camera_height = *height;
    options->quiet = GetVerbosity() == Verbosity::kQuiet;
    const calib::CalibOdomCameraResult result = calib::RunCalibOdomCameraImpl(*options);
    std::printf("%s", result.summary.c_str());
    for (const auto& f : result.files_written) std::printf("wrote %s\n", f.string().c_str());
  });
}

void AddGroundCommand(CLI::App& calib) {
  auto options = std::make_shared<calib::CalibGroundOptions>();
  auto height = std::make_shared<double>(0.0);
  CLI::App* cmd = calib.add_subcommand(
      "ground",
      "Calibrate the floor plane in the camera frame (n . X + d = 0) from >= 4 floor points marked in\n"
      "two images at two robot poses (ground_pairs.yaml, `org annotate ground-pairs`): homography\n"
      "(RANSAC when more than 4 pairs), decomposition (Malis & Vargas), choice by visibility and by\n"
      "agreement with the odometry (pose_a, pose_b and the bundle's T_base_camera), the camera height\n"
      "d from the odometry's translation, and a Ceres refinement of n and d by transfer error.\n"
      "Refuses collinear points, identical poses and near-pure rotation. Without poses, or before the\n"
      "bundle has T_base_camera (the paper's order: intrinsics, then the ground), the normal is\n"
      "chosen by the stated assumption (closest to the camera's -y) and d must be --camera-height.\n"
      "Reports the residual per pair (px), n and d with 1 sigma, and cross-checks against\n"
      "T_base_camera when the bundle has it (warns above 0.5 deg or 1 cm). Writes the ground section\n"
      "of calibration.yaml with a provenance entry, other sections kept, and\n"
      "ground_report/ground_pairs.png.");
  cmd->add_option("pairs", options->pairs, "ground_pairs.yaml (formats.md s.6)")->required();
  cmd->add_option("-c,--calib", options->calibration, "calibration.yaml to read and update")->required();
  cmd->add_option("--camera-height", *height,
                  "Camera height (m), used when the pairs have no poses or the bundle has no T_base_camera yet");
  cmd->add_option("--report", options->report_dir,
                  "Folder for the report picture (default: ground_report/ next to calibration.yaml)");
  cmd->add_option("--ransac-threshold", options->solver.ransac_threshold_px, "RANSAC inlier threshold (px)")
      ->capture_default_str();
  cmd->add_option("--max-angle", options->cross_check.max_angle_deg,
                  "Cross-check: warn above this angle between the normals (deg)")
      ->capture_default_str();
  cmd->add_option("--max-distance", options->cross_check.max_distance_m,
                  "Cross-check: warn above this distance difference (m)")
      ->capture_default_str();
  cmd->add_flag("!--no-refine", options->solver.refine, "Keep the decomposition's n (no transfer-error refinement)");
  cmd->add_flag("--dry-run", options->dry_run, "Compute and report, write nothing");
  cmd->callback([options, height, cmd] {
    if (cmd->count("--camera-height") > 0) options->camera_height = *height;
    options->quiet = GetVerbosity() == Verbosity::kQuiet;
    const calib::CalibGroundResult result = calib::RunCalibGroundImpl(*options);
    std::printf("%s", result.summary.c_str());
    for (const auto& f : result.files_written) std::printf("wrote %s\n", f.string().c_str());
  });
}

}  // namespace

void AddCalibRigCommands(CLI::App& calib) {
  AddOdomCameraCommand(calib);
  AddGroundCommand(calib);
}

}  // namespace org::apps
