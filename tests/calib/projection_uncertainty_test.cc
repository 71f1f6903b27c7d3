#include "calib/projection_uncertainty.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace org::calib {
namespace {

CameraModel Camera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  c.distortion = {-0.1, 0.01, 0, 0};
  return c;
}

TEST(ProjectionUncertainty, PrincipalPointOnlyGivesUniformSigma) {
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(8, 8);
  cov(2, 2) = 0.25;  // sigma cx = 0.5 px
  const ProjectionUncertainty u = ComputeProjectionUncertainty(Camera(), cov);
  EXPECT_NEAR(u.min_px, 0.5, 1e-9);
  EXPECT_NEAR(u.max_px, 0.5, 1e-9);
}

TEST(ProjectionUncertainty, FocalUncertaintyGrowsTowardsTheEdges) {
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(8, 8);
  cov(0, 0) = cov(1, 1) = 1.0;  // sigma f = 1 px
  const ProjectionUncertainty u = ComputeProjectionUncertainty(Camera(), cov);
  EXPECT_LT(u.centre_px, 0.01);
  EXPECT_GT(u.corner_px, 0.5);
  // At the image corner x_d * sigma_f, with |x_d| ~ 320 / 500.
  EXPECT_NEAR(u.corner_px, 0.6, 0.06);
  const cv::Mat img = DrawProjectionUncertainty(u, 640, 480);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.type(), CV_8UC3);
}

TEST(ProjectionUncertainty, WrongCovarianceSizeIsAnError) {
  EXPECT_THROW(ComputeProjectionUncertainty(Camera(), Eigen::MatrixXd::Zero(4, 4)), Error);
}

}  // namespace
}  // namespace org::calib
