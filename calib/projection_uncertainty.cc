#include "calib/projection_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "calib/reprojection_cost.h"
#include "core/error.h"

namespace org::calib {

bool ProjectionUncertaintyOptions::Check(std::string* why) const {
  if (grid_cols < 2 || grid_cols > 2000) {
    if (why) *why = "grid_cols must be in [2, 2000]";
    return false;
  }
  return true;
}

ProjectionUncertainty ComputeProjectionUncertainty(const CameraModel& camera, const Eigen::MatrixXd& covariance,
                                                   const ProjectionUncertaintyOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("projection uncertainty: " + why);
  const int nd = static_cast<int>(camera.distortion.size());
  ORG_CHECK(covariance.rows() == 4 + nd && covariance.cols() == 4 + nd)
      << "covariance " << covariance.rows() << "x" << covariance.cols() << " for " << 4 + nd << " parameters";
  ProjectionUncertainty out;
  out.cell_size_px = static_cast<double>(camera.width) / options.grid_cols;
  const int rows = std::max(2, static_cast<int>(std::lround(camera.height / out.cell_size_px)));
  out.sigma_px = cv::Mat(rows, options.grid_cols, CV_64FC1);
  out.min_px = 1e300;
  out.max_px = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < options.grid_cols; ++c) {
      const Eigen::Vector2d px((c + 0.5) * out.cell_size_px - 0.5, (r + 0.5) * camera.height / rows - 0.5);
      const Eigen::Vector3d ray = camera.Unproject(px);
      const Eigen::MatrixXd jac = ProjectionJacobianWrtIntrinsics(camera, nd, ray, nullptr);
      const Eigen::Matrix2d cov = jac * covariance * jac.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      const double s = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
      out.sigma_px.at<double>(r, c) = s;
      out.min_px = std::min(out.min_px, s);
      out.max_px = std::max(out.max_px, s);
    }
  }
  out.centre_px = out.sigma_px.at<double>(rows / 2, options.grid_cols / 2);
  out.corner_px = std::max({out.sigma_px.at<double>(0, 0), out.sigma_px.at<double>(0, options.grid_cols - 1),
                            out.sigma_px.at<double>(rows - 1, 0),
                            out.sigma_px.at<double>(rows - 1, options.grid_cols - 1)});
  return out;
}

cv::Mat DrawProjectionUncertainty(const ProjectionUncertainty& u, int width, int height) {
  ORG_CHECK(!u.sigma_px.empty()) << "empty uncertainty grid";
  const double top = std::max(u.max_px, 1e-9);
  cv::Mat scaled;
  u.sigma_px.convertTo(scaled, CV_8UC1, 255.0 / top);
  cv::Mat big;
  cv::resize(scaled, big, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  cv::Mat colour;
  cv::applyColorMap(big, colour, cv::COLORMAP_TURBO);
  // Legend: a colour bar with its scale.
  const int bar_w = std::max(100, width / 4), bar_h = std::max(12, height / 40);
  const cv::Rect bar(width - bar_w - 20, height - bar_h - 40, bar_w, bar_h);
  cv::Mat ramp(1, bar_w, CV_8UC1);
  for (int i = 0; i < bar_w; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(255 * i / (bar_w - 1));
  cv::Mat ramp_big, ramp_col;
  cv::resize(ramp, ramp_big, bar.size(), 0, 0, cv::INTER_NEAREST);
  cv::applyColorMap(ramp_big, ramp_col, cv::COLORMAP_TURBO);
  ramp_col.copyTo(colour(bar));
  cv::rectangle(colour, bar, cv::Scalar(255, 255, 255), 1);
  const double font = std::max(0.4, width / 1600.0);
  char text[128];
  std::snprintf(text, sizeof(text), "0 px");
  cv::putText(colour, text, {bar.x, bar.y - 6}, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  std::snprintf(text, sizeof(text), "%.3f px", top);
  cv::putText(colour, text, {bar.x + bar_w - static_cast<int>(80 * font / 0.5), bar.y - 6}, cv::FONT_HERSHEY_SIMPLEX,
              font, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::snprintf(text, sizeof(text), "projection uncertainty (1 sigma, worst direction): centre %.3f px, corners %.3f px",
                u.centre_px, u.corner_px);
  cv::putText(colour, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return colour;
}

}  // namespace org::calib
