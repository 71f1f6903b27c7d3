// `org calib intrinsics` on boards rendered by the sim's ray tracer
// (`org sim calib-intrinsics`), against its ground_truth.json: both models,
// with distortion. fx, fy within 0.1 %, cx, cy within 0.5 px, the mapping
// of rays to pixels within 0.1 px where the views saw corners (the views
// reach the image corners), and the reported sigma
// covering the true error; detected corners against the true projections.

#include <algorithm>
#include <cmath>
#include <vector>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calib/aprilgrid_detector.h"
#include "calib/intrinsics_calibration.h"
#include "core/atomic_file.h"
#include "sim/calibration_recordings.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;

CameraModel CameraFromJson(const nlohmann::json& j) {
  CameraModel c;
  c.type = CameraModelTypeFromString(j.at("model").get<std::string>());
  c.width = j.at("width").get<int>();
  c.height = j.at("height").get<int>();
  c.fx = j.at("fx").get<double>();
  c.fy = j.at("fy").get<double>();
  c.cx = j.at("cx").get<double>();
  c.cy = j.at("cy").get<double>();
  c.distortion = j.at("distortion").get<std::vector<double>>();
  return c;
}

// Largest |estimate.Project(truth.Unproject(px)) - px| over a 25 x 25 grid
// of pixels; with `seen` only at pixels within 20 px of a true corner of
// some view (where the data determine the distortion; beyond, the
// polynomial is extrapolated and only the reported uncertainty applies).
double MaxMappingDifference(const CameraModel& truth, const CameraModel& estimate,
                            const std::vector<Eigen::Vector2d>* seen = nullptr) {
  double worst = 0;
  for (int v = 0; v <= 24; ++v) {
    for (int u = 0; u <= 24; ++u) {
      const Eigen::Vector2d px(u * (truth.width - 1) / 24.0, v * (truth.height - 1) / 24.0);
      if (seen) {
        bool near = false;
        for (const Eigen::Vector2d& c : *seen) near = near || (c - px).squaredNorm() < 400.0;
        if (!near) continue;
      }
      worst = std::max(worst, (estimate.Project(truth.Unproject(px)) - px).norm());
    }
  }
  return worst;
}

void CalibrateSimRecording(const std::string& model) {
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", "target_type: aprilgrid\ntagCols: 5\ntagRows: 4\ntagSize: 0.05\ntagSpacing: 0.3\n");
  sim::SimCalibIntrinsicsOptions so;
  so.target = dir / "target.yaml";
  so.out = dir / "rec";
  so.views = 10;
  so.model = model;
  so.samples_per_axis = 1;  // one ray per pixel, 8 x 8 on the pixels an edge crosses
  so.edge_samples_per_axis = 8;
  so.progress.quiet = true;
  sim::SimulateCalibIntrinsics(so);
  std::ifstream in(dir.path() / "rec" / "ground_truth.json");
  const nlohmann::json truth_json = nlohmann::json::parse(in);
  const CameraModel truth = CameraFromJson(truth_json.at("camera"));

  CalibIntrinsicsOptions o;
  o.input = dir / "rec" / "images";
  o.target = dir / "rec" / "target.yaml";
  o.output = dir / "calibration.yaml";
  o.model = model;
  o.quiet = true;
  const CalibIntrinsicsResult r = RunCalibIntrinsicsImpl(o);
  std::printf("%s\n", r.summary.c_str());
  const CameraModel& cam = r.solution.camera;
  EXPECT_NEAR(cam.fx, truth.fx, 1e-3 * truth.fx);
  EXPECT_NEAR(cam.fy, truth.fy, 1e-3 * truth.fy);
  EXPECT_NEAR(cam.cx, truth.cx, 0.5);
  EXPECT_NEAR(cam.cy, truth.cy, 0.5);
  std::vector<Eigen::Vector2d> seen;
  for (const nlohmann::json& view : truth_json.at("views")) {
    for (const nlohmann::json& c : view.at("corners")) seen.emplace_back(c.at(1).get<double>(), c.at(2).get<double>());
  }
  // The distortion alone (K checked above): the estimated coefficients with the true K.
  CameraModel distortion_only = truth;
  distortion_only.distortion = cam.distortion;
  const double seen_diff = MaxMappingDifference(truth, distortion_only, &seen);
  const double full_diff = MaxMappingDifference(truth, distortion_only);
  std::printf("distortion vs truth: max %.3f px where corners were seen, %.3f px over the whole image; "
              "whole mapping (with K) %.3f px\n",
              seen_diff, full_diff, MaxMappingDifference(truth, cam, &seen));
  EXPECT_LT(seen_diff, 0.1);
  ASSERT_TRUE(r.solution.covariance_ok);
  const double t[4] = {truth.fx, truth.fy, truth.cx, truth.cy};
  for (int i = 0; i < 4; ++i) {
    std::printf("%s: estimate %.4f truth %.4f sigma %.4f (%.2f sigma)\n", r.solution.parameter_names[i].c_str(),
                r.solution.parameters[i], t[i], r.solution.sigmas[i],
                std::abs(r.solution.parameters[i] - t[i]) / r.solution.sigmas[i]);
    EXPECT_LT(std::abs(r.solution.parameters[i] - t[i]), 3 * r.solution.sigmas[i]) << r.solution.parameter_names[i];
  }

  // Detected corners against the true projections of the first view.
  const nlohmann::json& view = truth_json.at("views").at(0);
  const CalibrationTarget target = CalibrationTarget::Read(o.target);
  AprilgridDetector detector(target);
  const cv::Mat image = cv::imread((dir.path() / "rec" / view.at("image").get<std::string>()).string());
  const AprilgridDetection det = detector.Detect(image);
  ASSERT_GT(det.view.corners.size(), 50u);
  double sum = 0;
  for (const CornerObservation& c : det.view.corners) {
    const auto& row = view.at("corners").at(c.id);
    ASSERT_EQ(row.at(0).get<int>(), c.id);
    sum += (c.pixel - Eigen::Vector2d(row.at(1).get<double>(), row.at(2).get<double>())).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum / det.view.corners.size()), 0.3);
}

// Detected AprilGrid corners on rendered views against the true projections:
// the renderer's anti-aliasing (8 x 8 rays on edge pixels), lens blur and
// pixel convention must put the corners within ~0.1 px.
double CornerRms(const std::string& target_yaml, int samples_per_axis, int views, double* worst_view) {
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", target_yaml);
  sim::SimCalibIntrinsicsOptions so;
  so.target = dir / "target.yaml";
  so.out = dir / "rec";
  so.views = views;
  so.samples_per_axis = samples_per_axis;
  so.edge_samples_per_axis = 8;
  so.progress.quiet = true;
  sim::SimulateCalibIntrinsics(so);
  std::ifstream in(dir.path() / "rec" / "ground_truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  const CalibrationTarget target = CalibrationTarget::Read(so.target);
  AprilgridDetector detector(target);
  double sum = 0, n = 0;
  *worst_view = 0;
  for (const nlohmann::json& view : truth.at("views")) {
    const cv::Mat image = cv::imread((dir.path() / "rec" / view.at("image").get<std::string>()).string());
    const AprilgridDetection det = detector.Detect(image);
    double vs = 0;
    for (const CornerObservation& c : det.view.corners) {
      const auto& row = view.at("corners").at(c.id);
      const double e = (c.pixel - Eigen::Vector2d(row.at(1).get<double>(), row.at(2).get<double>())).squaredNorm();
      vs += e;
    }
    const size_t m = det.view.corners.size();
    std::printf("  %s: %zu of %d corners, rms %.3f px\n", view.at("image").get<std::string>().c_str(), m,
                target.NumPoints(), m ? std::sqrt(vs / m) : -1.0);
    if (m) *worst_view = std::max(*worst_view, std::sqrt(vs / m));
    sum += vs;
    n += m;
  }
  return n > 0 ? std::sqrt(sum / n) : 1e9;
}

TEST(SimIntrinsicsE2E, RenderedCornersLandOnTheTruth) {
  double worst = 0;
  const double rms = CornerRms("target_type: aprilgrid\ntagCols: 6\ntagRows: 5\ntagSize: 0.04\ntagSpacing: 0.3\n", 1,
                               3, &worst);
  std::printf("aprilgrid corners: rms %.3f px, worst view %.3f px\n", rms, worst);
  EXPECT_LT(rms, 0.1);
}

TEST(SimIntrinsicsE2E, Radtan) { CalibrateSimRecording("pinhole-radtan"); }
TEST(SimIntrinsicsE2E, Equidistant) { CalibrateSimRecording("pinhole-equidistant"); }

}  // namespace
}  // namespace org::calib
