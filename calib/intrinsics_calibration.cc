#include "calib/intrinsics_calibration.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include <yaml-cpp/yaml.h>

#include "calib/camera_export.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/version.h"
#include "core/yaml_fields.h"

namespace org::calib {

namespace fs = std::filesystem;

bool CalibIntrinsicsOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (input.empty()) return fail("no input given (a folder of images, a video or an ORG sequence)");
  if (target.empty()) return fail("no target.yaml given");
  if (output.empty()) return fail("no output calibration.yaml given");
  if (model != "pinhole-radtan" && model != "pinhole-equidistant") {
    return fail("unknown model '" + model + "' (expected pinhole-radtan or pinhole-equidistant)");
  }
  if (!(max_rms_px > 0)) return fail("max_rms_px must be > 0");
  std::string sub;
  IntrinsicsSolverOptions s = solver;
  s.model = CameraModelTypeFromString(model);
  if (!s.Check(&sub)) return fail("solver: " + sub);
  if (!aprilgrid.Check(&sub)) return fail("aprilgrid: " + sub);
  if (!checkerboard.Check(&sub)) return fail("checkerboard: " + sub);
  if (!selection.Check(&sub)) return fail("selection: " + sub);
  if (!uncertainty.Check(&sub)) return fail("uncertainty: " + sub);
  return true;
}

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

YAML::Node Provenance(const CalibIntrinsicsOptions& o, const CalibIntrinsicsResult& r,
                      const CalibrationTarget& target) {
  YAML::Node p(YAML::NodeType::Map);
  p["tool"] = std::string("org calib intrinsics ") + kVersion;
  p["input"] = fs::absolute(o.input).string();
  p["target"] = target.Describe();
  p["views_used"] = r.solution.num_views_used;
  p["corners_used"] = r.solution.num_corners - r.solution.num_rejected;
  p["corners_rejected"] = r.solution.num_rejected;
  p["rms_px"] = DoubleNode(r.solution.rms_px);
  p["loss"] = RobustLossToString(o.solver.loss);
  if (r.solution.covariance_ok) {
    YAML::Node sig(YAML::NodeType::Map);
    for (size_t i = 0; i < r.solution.parameters.size(); ++i) {
      sig[r.solution.parameter_names[i]] = DoubleNode(r.solution.sigmas[i]);
    }
    p["sigma"] = sig;
  }
  return p;
}

}  // namespace

CalibIntrinsicsResult RunCalibIntrinsicsImpl(const CalibIntrinsicsOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("calib intrinsics: " + why);
  const CalibrationTarget target = CalibrationTarget::Read(options.target);
  const ImageSource source = ResolveImageSource(options.input);
  IntrinsicsSolverOptions solver = options.solver;
  solver.model = CameraModelTypeFromString(options.model);
  if (solver.model != CameraModelType::kPinholeRadtan) solver.radtan_k3 = false;
  solver.min_corners_per_view = std::min(solver.min_corners_per_view, options.selection.min_corners);

  CalibIntrinsicsResult result;
  std::unique_ptr<AprilgridDetector> aprilgrid;
  if (target.type == TargetType::kAprilgrid) aprilgrid = std::make_unique<AprilgridDetector>(target, options.aprilgrid);

  // Detection over the input.
  const auto t_detect = std::chrono::steady_clock::now();
  ViewSelector selector(options.selection);
  ProgressOptions po;
  po.quiet = options.quiet;
  Progress progress("detecting " + target.Describe(), source.num_frames, po);
  int width = 0, height = 0;
  int out_of_grid = 0, tags_seen = 0, max_id = -1;
  cv::Mat example;
  size_t example_corners = 0;
  ForEachFrame(source, options.selection, [&](const std::string& name, const cv::Mat& image) {
    ++result.frames_read;
    if (width == 0) {
      width = image.cols;
      height = image.rows;
    } else if (image.cols != width || image.rows != height) {
      throw Error(name + ": image size " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                  " differs from the first frame's " + std::to_string(width) + "x" + std::to_string(height));
    }
    if (selector.SkipBeforeDetection(image)) {
      ++result.frames_skipped_similar;
      progress.Add(1, "skipped (similar)");
      return true;
    }
    TargetView view;
    if (aprilgrid) {
      const AprilgridDetection det = aprilgrid->Detect(image, name);
      out_of_grid += det.num_out_of_grid;
      tags_seen += det.num_tags + det.num_out_of_grid;
      max_id = std::max(max_id, det.max_id_seen);
      view = det.view;
    } else {
      view = DetectCheckerboard(image, target, options.checkerboard, name);
    }
    const std::string verdict = selector.Consider(view);
    if (verdict.empty()) {
      if (view.corners.size() > example_corners) {
        example_corners = view.corners.size();
        example = image.clone();
      }
    } else if (verdict.rfind("too similar", 0) == 0) {
      ++result.frames_skipped_similar;
    } else {
      result.frames_dropped.emplace_back(name, verdict);
    }
    progress.Add(1, std::to_string(selector.kept().size()) + " views");
    return !selector.Full();
  });
  progress.Finish();
  result.detection_seconds = Seconds(t_detect);
  result.views = selector.kept();

  if (target.type == TargetType::kAprilgrid && tags_seen > 0 && out_of_grid > 0.1 * tags_seen) {
    throw Error(options.target.string() + ": the images show tag36h11 ids up to " + std::to_string(max_id) +
                " but the target has only " + std::to_string(target.NumTags()) + " tags (" + target.Describe() +
                "): wrong tagRows or tagCols?");
  }
  if (result.views.empty()) {
    std::string msg = "no calibration target (" + target.Describe() + ") found in " +
                      std::to_string(result.frames_read) + " frames of " + options.input.string();
    if (target.type == TargetType::kCheckerboard) {
      msg += " (checkerboards must be fully visible; check targetRows/targetCols count inner corners)";
    }
    if (!result.frames_dropped.empty()) msg += "; e.g. " + result.frames_dropped.front().first + ": " +
                                               result.frames_dropped.front().second;
    throw Error(msg);
  }

  const auto t_solve = std::chrono::steady_clock::now();
  result.solution = SolveIntrinsics(result.views, width, height, solver);
  result.solve_seconds = Seconds(t_solve);
  const IntrinsicsSolution& s = result.solution;
  if (s.rms_px > options.max_rms_px) {
    throw Error("calib intrinsics: RMS reprojection error " + FormatDouble(s.rms_px) + " px exceeds " +
                FormatDouble(options.max_rms_px) +
                " px; nothing written (wrong target.yaml tagSize/tagCols/spacing, or the wrong camera model?)");
  }
  result.coverage = CheckCoverage(s, result.views);
  if (s.covariance_ok) result.uncertainty = ComputeProjectionUncertainty(s.camera, s.covariance, options.uncertainty);
  const ProjectionUncertainty* unc = s.covariance_ok ? &result.uncertainty : nullptr;

  std::string summary = FormatIntrinsicsSummary(s, result.coverage, unc);
  char line[256];
  std::snprintf(line, sizeof(line),
                "\n  input: %s (%s), %zu frames read, %zu views kept, %zu skipped as too similar, %zu dropped",
                options.input.string().c_str(), ImageSourceKindToString(source.kind).c_str(), result.frames_read,
                result.views.size(), result.frames_skipped_similar, result.frames_dropped.size());
  summary += line;
  for (const auto& [name, reason] : result.frames_dropped) summary += "\n    dropped " + name + ": " + reason;
  std::snprintf(line, sizeof(line), "\n  time: detection %.2f s, solve %.2f s", result.detection_seconds,
                result.solve_seconds);
  summary += line;

  // Outputs: report, bundle, exports.
  const fs::path report_dir =
      options.report_dir.empty() ? fs::absolute(options.output).parent_path() / "intrinsics_report" : options.report_dir;
  result.files_written = WriteIntrinsicsReport(report_dir, s, result.views, example, unc);
  WriteCameraToBundle(options.output, s.camera, Provenance(options, result, target));
  result.files_written.push_back(options.output);
  if (!options.export_ros.empty()) {
    WriteFileAtomic(options.export_ros, RosCameraInfoYaml(s.camera, options.camera_name));
    result.files_written.push_back(options.export_ros);
  }
  if (!options.export_kalibr.empty()) {
    std::string warning;
    WriteFileAtomic(options.export_kalibr, KalibrCamchainYaml(s.camera, "/" + options.camera_name + "/image_raw",
                                                              &warning));
    if (!warning.empty()) summary += "\n  warning: " + warning;
    result.files_written.push_back(options.export_kalibr);
  }
  summary += "\n  wrote:";
  for (const fs::path& p : result.files_written) summary += " " + p.string();
  result.summary = summary;
  return result;
}

bool TargetPdfOptions::Check(std::string* why) const {
  if (target.empty()) {
    if (why) *why = "no target.yaml given";
    return false;
  }
  if (output.empty()) {
    if (why) *why = "no output file given (-o board.pdf or board.png)";
    return false;
  }
  return print.Check(why);
}

std::string RunTargetPdfImpl(const TargetPdfOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("calib target-pdf: " + why);
  const CalibrationTarget target = CalibrationTarget::Read(options.target);
  WriteTargetPrintout(target, options.output, options.print);
  const TargetRect ext = target.Extent();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "wrote %s: %s, pattern %.4f x %.4f m plus %.3f m margin (print at 100 %% scale)",
                options.output.string().c_str(), target.Describe().c_str(), ext.max.x() - ext.min.x(),
                ext.max.y() - ext.min.y(), options.print.margin_m);
  return buf;
}

}  // namespace org::calib
