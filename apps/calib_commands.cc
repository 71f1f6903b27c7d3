// org calib: the rig's calibration, written into calibration.yaml; and
// `org calib check` / `org calib show`, which read it.

#include <cstdio>
#include <memory>

#include "apps/command_groups.h"
#include "calib/bundle_check.h"
#include "calib/bundle_report.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::apps {

namespace {

void AddCheckCommand(CLI::App& calib) {
  auto options = std::make_shared<calib::CalibCheckOptions>();
  CLI::App* cmd = calib.add_subcommand(
      "check",
      "Does this calibration bundle agree with this robot's recordings? For each sequence of ROOT:\n"
      "frame pairs (t, t-k) over which the base moved --min-translation (turns in place alone do not\n"
      "count: they move the floor and its reflections alike);\n"
      "the bundle's floor homography between them (formats.md s.4: odometry, T_base_camera, ground)\n"
      "warps frame t-k into t; textured floor corners of t (the labels' floor where a frame is\n"
      "labelled, else the image below the horizon the ground plane gives) are tracked into the\n"
      "warped frame (Lucas-Kanade, round trip checked) and one homography is fitted to them by RANSAC,\n"
      "so reflections and obstacles, which do not move as the floor does, fall out. The residual is\n"
      "the RMS of the bundle's prediction against those floor tracks (px). Per sequence: pass\n"
      "(residual <= --max-residual), FAIL, or undecidable (too little floor texture or motion: never\n"
      "a pass). A failure is explained by the single change of the bundle (pitch, roll, yaw of the\n"
      "mount, height, x/y offset) that fits the tracks best, with its size. Writes, per sequence, a\n"
      "picture of frame t-k warped by the bundle beside frame t and their difference, and\n"
      "summary.txt, into --report (default ROOT/calib_check). Exits 1 when any sequence fails.");
  cmd->add_option("root", options->root, "ORG dataset root")->required();
  cmd->add_option("-c,--calib", options->calibration, "calibration.yaml to check (default ROOT/calibration.yaml)");
  cmd->add_option("--split", options->split, "Only this split (train or test)");
  cmd->add_option("--report", options->report_dir, "Folder for the pictures and summary.txt (default ROOT/calib_check)");
  cmd->add_option("--max-residual", options->max_residual_px, "Pass at most this residual (px)")->capture_default_str();
  cmd->add_option("--min-translation", options->min_translation_m, "Frame pairs: the base moved at least this (m)")
      ->capture_default_str();
  cmd->add_option("--max-gap", options->max_gap, "Frame pairs: at most this many frames apart")->capture_default_str();
  cmd->add_option("--max-pairs", options->max_pairs, "Frame pairs per sequence")->capture_default_str();
  cmd->add_option("--ransac-threshold", options->ransac_threshold_px, "Floor homography: RANSAC threshold (px)")
      ->capture_default_str();
  cmd->add_option("--min-inliers", options->min_inliers, "A usable pair has at least this many floor tracks")
      ->capture_default_str();
  cmd->add_option("--min-pairs", options->min_pairs, "A verdict needs at least this many usable pairs")
      ->capture_default_str();
  cmd->add_option("--min-texture-snr", options->tracking.min_texture_snr,
                  "Floor corners: structure-tensor eigenvalue at least this many times the noise's")
      ->capture_default_str();
  cmd->add_option("--max-range", options->tracking.max_range_m,
                  "Unlabelled frames: the floor within this distance of the camera (m)")
      ->capture_default_str();
  cmd->add_flag("!--no-pictures", options->pictures, "Write no pictures");
  cmd->callback([options] {
    options->quiet = GetVerbosity() == Verbosity::kQuiet;
    const calib::CalibCheckResult result = calib::RunCalibCheckImpl(*options);
    std::printf("%s", result.summary.c_str());
    for (const auto& f : result.files_written) std::printf("wrote %s\n", f.string().c_str());
    if (result.failed > 0) {
      throw Error("calib check: " + std::to_string(result.failed) + " sequence(s) disagree with the bundle");
    }
  });
}

void AddShowCommand(CLI::App& calib) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = calib.add_subcommand(
      "show",
      "What a calibration bundle holds: per section (camera, T_base_camera, ground, odometry) its\n"
      "values with 1 sigma, which tool measured it from which inputs and when (its provenance\n"
      "entry), and what is still assumed rather than measured (a camera height from a tape measure,\n"
      "a ground plane derived from T_base_camera, a normal chosen by the looks-ahead prior, nominal\n"
      "wheels); missing sections with the command that writes each; the agreement of T_base_camera\n"
      "and ground.");
  cmd->add_option("bundle", *path, "calibration.yaml")->required();
  cmd->callback([path] { std::printf("%s", calib::RunCalibShowImpl(*path).c_str()); });
}

}  // namespace

void AddCalibCommands(CLI::App& root) {
  CLI::App* calib = root.add_subcommand(
      "calib", "Calibrate a rig: camera intrinsics, odometry-camera extrinsics, ground plane; check and show a bundle");
  calib->require_subcommand(1);
  AddCalibIntrinsicsCommands(*calib);
  AddCalibRigCommands(*calib);
  AddCheckCommand(*calib);
  AddShowCommand(*calib);
}

}  // namespace org::apps
