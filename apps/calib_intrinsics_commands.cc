// org calib intrinsics | target-pdf: camera intrinsics from target views, and
// printable targets. Flags bind to calib/intrinsics_calibration.h's options.

#include <cstdio>
#include <memory>

#include "apps/command_groups.h"
#include "calib/intrinsics_calibration.h"
#include "core/logging.h"

namespace org::apps {

namespace {

void AddIntrinsicsCommand(CLI::App& calib) {
  auto options = std::make_shared<calib::CalibIntrinsicsOptions>();
  auto loss = std::make_shared<std::string>("huber");
  CLI::App* cmd = calib.add_subcommand(
      "intrinsics",
      "Calibrate the camera's intrinsics from views of an AprilGrid or a checkerboard (Kalibr target.yaml).\n"
      "Detects the target in every frame (skipping near-duplicates and frames with too few corners),\n"
      "initialises in closed form (Zhang), refines intrinsics and every view's pose with Ceres under a\n"
      "robust loss with k-sigma outlier rejection, and reports RMS (true RMS of the 2D error), per-view\n"
      "RMS, parameters +- 1 sigma and the projection uncertainty across the image. Writes the camera\n"
      "section of calibration.yaml (other sections kept) and report images.");
  cmd->add_option("input", options->input,
                  "A folder of images, a video file, or an ORG dataset root / sequence image folder")
      ->required();
  cmd->add_option("-t,--target", options->target, "Kalibr target.yaml (aprilgrid or checkerboard)")->required();
  cmd->add_option("-o,--output", options->output, "calibration.yaml to create or update (camera section)")
      ->required();
  cmd->add_option("--model", options->model, "Camera model: pinhole-radtan or pinhole-equidistant")
      ->capture_default_str();
  cmd->add_flag("--k3", options->solver.radtan_k3, "pinhole-radtan: also estimate k3 (5 coefficients)");
  cmd->add_option("--report", options->report_dir,
                  "Folder for the report images (default: intrinsics_report/ next to the output)");
  cmd->add_option("--export-ros", options->export_ros, "Also write a ROS camera_info YAML file");
  cmd->add_option("--export-kalibr", options->export_kalibr, "Also write a Kalibr camchain YAML file");
  cmd->add_option("--camera-name", options->camera_name, "camera_name (ROS) and topic /<name>/image_raw (Kalibr)")
      ->capture_default_str();
  cmd->add_option("--loss", *loss, "Robust loss on each corner: none, huber or cauchy")->capture_default_str();
  cmd->add_option("--loss-scale", options->solver.loss_scale_px, "Robust loss scale (px)")->capture_default_str();
  cmd->add_flag("!--no-outlier-rejection", options->solver.reject_outliers, "Keep every corner (no k-sigma rejection)");
  cmd->add_option("--k-sigma", options->solver.outlier_k_sigma, "Reject corners beyond k sigma")->capture_default_str();
  cmd->add_option("--min-corners", options->selection.min_corners, "Drop frames with fewer corners")
      ->capture_default_str();
  cmd->add_option("--min-motion", options->selection.min_corner_motion,
                  "Skip a view whose corners moved less than this fraction of the image diagonal")
      ->capture_default_str();
  cmd->add_option("--video-stride", options->selection.video_stride, "Video input: use every n-th frame")
      ->capture_default_str();
  cmd->add_option("--max-views", options->selection.max_views, "Stop after this many kept views (0: all)")
      ->capture_default_str();
  cmd->add_option("--max-rms", options->max_rms_px, "Fail (write nothing) above this RMS (px)")->capture_default_str();
  cmd->add_option("--decimate", options->aprilgrid.quad_decimate,
                  "AprilGrid: detect quads on an image decimated by this factor (corners refined at full size)")
      ->capture_default_str();
  cmd->add_option("--threads", options->solver.num_threads, "Threads for the solver")->capture_default_str();
  cmd->callback([options, loss] {
    options->solver.loss = calib::RobustLossFromString(*loss);
    options->quiet = GetVerbosity() == Verbosity::kQuiet;
    const calib::CalibIntrinsicsResult result = calib::RunCalibIntrinsicsImpl(*options);
    std::printf("%s\n", result.summary.c_str());
  });
}

void AddTargetPdfCommand(CLI::App& calib) {
  auto options = std::make_shared<calib::TargetPdfOptions>();
  CLI::App* cmd = calib.add_subcommand(
      "target-pdf",
      "Render a Kalibr target.yaml as a printable board at true scale: .pdf (vector) or .png (--dpi).\n"
      "AprilGrids are drawn as Kalibr draws them (tag36h11, 2-bit black border, corner squares).\n"
      "Print at 100 % (no 'fit to page') and measure a tag: its black square must be tagSize.");
  cmd->add_option("target", options->target, "Kalibr target.yaml")->required();
  cmd->add_option("-o,--output", options->output, "Output file: board.pdf or board.png")->required();
  cmd->add_option("--margin", options->print.margin_m, "White margin around the pattern (m)")->capture_default_str();
  cmd->add_option("--dpi", options->print.dpi, "PNG resolution (dots per inch)")->capture_default_str();
  cmd->callback([options] { std::printf("%s\n", calib::RunTargetPdfImpl(*options).c_str()); });
}

}  // namespace

void AddCalibIntrinsicsCommands(CLI::App& calib) {
  AddIntrinsicsCommand(calib);
  AddTargetPdfCommand(calib);
}

}  // namespace org::apps
