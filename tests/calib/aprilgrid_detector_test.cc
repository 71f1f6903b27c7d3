#include "calib/aprilgrid_detector.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "calib/synthetic_views.h"
#include "calib/target_render.h"
#include "core/error.h"

namespace org::calib {
namespace {

CalibrationTarget Grid() {
  AprilgridParams p;
  p.tag_cols = 4;
  p.tag_rows = 3;
  p.tag_size = 0.06;
  p.tag_spacing = 0.3;
  return CalibrationTarget::Aprilgrid(p);
}

CameraModel Camera() {
  CameraModel c;
  c.width = 800;
  c.height = 600;
  c.fx = c.fy = 700;
  c.cx = 401.5;
  c.cy = 298.3;
  c.distortion = {-0.12, 0.03, 0, 0};
  return c;
}

TEST(AprilgridDetector, FindsEveryCornerOfARenderedBoardAtSubPixelAccuracy) {
  const CalibrationTarget target = Grid();
  const CameraModel camera = Camera();
  const Eigen::Vector3d centre(0.13, 0.095, 0);
  const Rigid3 pose = LookAtTarget(centre + Eigen::Vector3d(0.12, -0.08, 0.45), centre, 0.1);
  const cv::Mat image = RenderTargetView(target, camera, pose);
  AprilgridDetector detector(target);
  const AprilgridDetection det = detector.Detect(image, "rendered");
  EXPECT_EQ(det.num_tags, target.NumTags());
  ASSERT_EQ(det.view.corners.size(), static_cast<size_t>(target.NumPoints()));
  double worst = 0, sum = 0;
  for (const CornerObservation& c : det.view.corners) {
    EXPECT_EQ(c.p_in_target, target.points[c.id]);
    const double e = (camera.Project(pose * c.p_in_target) - c.pixel).norm();
    worst = std::max(worst, e);
    sum += e * e;
  }
  const double rms = std::sqrt(sum / det.view.corners.size());
  std::printf("corner error against the rendered truth: RMS %.3f px, worst %.3f px\n", rms, worst);
  EXPECT_LT(rms, 0.2);
  EXPECT_LT(worst, 0.4);
}

TEST(AprilgridDetector, RotatedBoardKeepsKalibrIds) {
  // Upside down: corner ids must follow the board, not the image.
  const CalibrationTarget target = Grid();
  const CameraModel camera = Camera();
  const Eigen::Vector3d centre(0.13, 0.095, 0);
  const Rigid3 pose = LookAtTarget(centre + Eigen::Vector3d(-0.05, 0.05, 0.5), centre, M_PI * 0.9);
  const cv::Mat image = RenderTargetView(target, camera, pose);
  AprilgridDetector detector(target);
  const AprilgridDetection det = detector.Detect(image);
  ASSERT_GT(det.view.corners.size(), 40u);
  for (const CornerObservation& c : det.view.corners) {
    EXPECT_LT((camera.Project(pose * c.p_in_target) - c.pixel).norm(), 0.5) << "point " << c.id;
  }
}

TEST(AprilgridDetector, PartialViewDropsTagsTouchingTheBorder) {
  const CalibrationTarget target = Grid();
  const CameraModel camera = Camera();
  // Board shifted so that its left part leaves the image.
  const Eigen::Vector3d centre(0.13, 0.095, 0);
  const Rigid3 pose = LookAtTarget(centre + Eigen::Vector3d(-0.1, 0, 0.35), centre + Eigen::Vector3d(-0.1, 0, 0), 0);
  const cv::Mat image = RenderTargetView(target, camera, pose);
  AprilgridDetector detector(target);
  const AprilgridDetection det = detector.Detect(image);
  EXPECT_GT(det.num_tags, 0);
  EXPECT_LT(det.num_tags, target.NumTags());
  for (const CornerObservation& c : det.view.corners) {
    EXPECT_GE(c.pixel.x(), 4.0);
    EXPECT_LT((camera.Project(pose * c.p_in_target) - c.pixel).norm(), 0.5);
  }
}

TEST(AprilgridDetector, BlankImageHasNoCorners) {
  // A blank image yields no corners and no error.
  const CalibrationTarget target = Grid();
  AprilgridDetector detector(target);
  const AprilgridDetection det = detector.Detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(200)));
  EXPECT_TRUE(det.view.corners.empty());
  EXPECT_EQ(det.num_tags, 0);
}

TEST(AprilgridDetector, RejectsCheckerboardTarget) {
  EXPECT_THROW({ AprilgridDetector d(CalibrationTarget::Checkerboard({})); }, Error);
}

}  // namespace
}  // namespace org::calib
