#include "calib/intrinsics_report.h"

#include <gtest/gtest.h>

#include "calib/synthetic_views.h"

namespace org::calib {
namespace {

IntrinsicsSolution FakeSolution(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Rigid3>& poses) {
  IntrinsicsSolution s;
  s.camera.width = 640;
  s.camera.height = 480;
  s.camera.fx = s.camera.fy = 500;
  s.camera.cx = 320;
  s.camera.cy = 240;
  s.camera.distortion = {0, 0, 0, 0};
  s.parameter_names = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"};
  s.parameters = {500, 500, 320, 240, 0, 0, 0, 0};
  for (size_t v = 0; v < poses.size(); ++v) {
    ViewSolution vs;
    vs.name = "v" + std::to_string(v);
    vs.used = true;
    vs.camera_from_target = poses[v];
    vs.rms_px = 0.1 * (v + 1);
    vs.num_corners = static_cast<int>(pixels.size());
    s.views.push_back(vs);
  }
  for (const Eigen::Vector2d& p : pixels) {
    CornerResidual r;
    r.pixel = p;
    r.error = Eigen::Vector2d(0.1, -0.05);
    s.residuals.push_back(r);
  }
  s.num_corners = static_cast<int>(pixels.size());
  s.num_views_used = static_cast<int>(poses.size());
  s.rms_px = 0.11;
  return s;
}

TEST(IntrinsicsReport, WarnsWhenImageCornersAreEmptyAndViewsLackTilt) {
  const Rigid3 frontal = LookAtTarget(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 0), 0);
  const IntrinsicsSolution s = FakeSolution({{320, 240}, {300, 200}, {340, 260}}, {frontal, frontal});
  const CoverageCheck c = CheckCoverage(s, std::vector<TargetView>(2));
  EXPECT_FALSE(c.image_corners_covered);
  EXPECT_EQ(c.zone_counts[1][1], 3);
  EXPECT_LT(c.max_tilt_deg, 1);
  ASSERT_EQ(c.warnings.size(), 2u);
  const std::string summary = FormatIntrinsicsSummary(s, c, nullptr);
  EXPECT_NE(summary.find("lack tilt"), std::string::npos);
  EXPECT_NE(summary.find("image corners"), std::string::npos);
  EXPECT_NE(summary.find("true RMS"), std::string::npos);
}

TEST(IntrinsicsReport, NoWarningsForGoodCoverage) {
  const Rigid3 a = LookAtTarget(Eigen::Vector3d(0.6, 0, 0.8), Eigen::Vector3d(0, 0, 0), 0);
  const Rigid3 b = LookAtTarget(Eigen::Vector3d(0, 0.6, 0.8), Eigen::Vector3d(0, 0, 0), 0);
  const IntrinsicsSolution s = FakeSolution({{10, 10}, {630, 10}, {10, 470}, {630, 470}, {320, 240}}, {a, b});
  const CoverageCheck c = CheckCoverage(s, std::vector<TargetView>(2));
  EXPECT_TRUE(c.image_corners_covered);
  EXPECT_GT(c.max_tilt_deg, 30);
  EXPECT_TRUE(c.warnings.empty());
  EXPECT_EQ(DrawPerViewErrors(s).type(), CV_8UC3);
  EXPECT_EQ(DrawReprojectionScatter(s).cols, 800);
  EXPECT_EQ(DrawCoverage(s, {}).cols, 640);
  EXPECT_EQ(DrawUndistorted(cv::Mat(480, 640, CV_8UC1, cv::Scalar(9)), s.camera).cols, 1280);
}

}  // namespace
}  // namespace org::calib
