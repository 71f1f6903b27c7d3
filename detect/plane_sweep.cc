#include "detect/plane_sweep.h"

#include <algorithm>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "core/error.h"

namespace org::detect {

bool PlaneSweepOptions::Check(std::string* why) const {
  std::ostringstream out;
  const bool below = std::any_of(heights.begin(), heights.end(), [](double h) { return h < 0; });
  const bool other = std::any_of(heights.begin(), heights.end(), [](double h) { return h >= 0; });
  if (!below || !other) out << "plane_sweep.heights needs a height below 0 and one at or above it; ";
  if (window < 1 || window % 2 == 0) out << "plane_sweep.window must be odd and >= 1, got " << window << "; ";
  if (!(tau > 0)) out << "plane_sweep.tau must be > 0, got " << tau << "; ";
  if (smoothing < 1 || smoothing % 2 == 0) out << "plane_sweep.smoothing must be odd and >= 1, got " << smoothing << "; ";
  if (why) *why = out.str();
  return out.str().empty();
}

cv::Mat UndistortedGrid(const CameraModel& camera, cv::Size size) {
  if (!camera.HasDistortion()) return cv::Mat();
  cv::Mat grid(size, CV_32FC2);
  tbb::parallel_for(0, size.height, [&](int y) {
    for (int x = 0; x < size.width; ++x) {
      const Eigen::Vector2d u = camera.UndistortPixel(Eigen::Vector2d(x, y));
      grid.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(u.x()), static_cast<float>(u.y()));
    }
  });
  return grid;
}

cv::Mat WarpByPlane(const cv::Mat& gray_s, const Eigen::Matrix3d& H, const CameraModel& camera, cv::Size size_t,
                    const cv::Mat& undistorted) {
  cv::Mat src = gray_s;
  if (src.type() != CV_32F) gray_s.convertTo(src, CV_32F);
  cv::Mat out;
  if (!camera.HasDistortion()) {
    cv::Mat h;
    cv::eigen2cv(H, h);
    cv::warpPerspective(src, out, h, size_t, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    return out;
  }
  const cv::Mat grid = undistorted.empty() ? UndistortedGrid(camera, size_t) : undistorted;
  ORG_CHECK(grid.size() == size_t && grid.type() == CV_32FC2) << "the undistorted grid must match frame t";
  cv::Mat map_x(size_t, CV_32F), map_y(size_t, CV_32F);
  tbb::parallel_for(0, size_t.height, [&](int y) {
    for (int x = 0; x < size_t.width; ++x) {
      const cv::Vec2f& u = grid.at<cv::Vec2f>(y, x);
      const Eigen::Vector3d m = H * Eigen::Vector3d(u[0], u[1], 1.0);
      const Eigen::Vector2d d = camera.DistortPixel(m.hnormalized());
      map_x.at<float>(y, x) = static_cast<float>(d.x());
      map_y.at<float>(y, x) = static_cast<float>(d.y());
    }
  });
  cv::remap(src, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat BelowFloorEvidence(const cv::Mat& gray_t, const cv::Mat& gray_s, const std::vector<PlaneHomography>& planes,
                           const CameraModel& camera, const PlaneSweepOptions& options) {
  ORG_CHECK(!gray_t.empty() && !gray_s.empty()) << "plane sweep needs both frames";
  cv::Mat t, s;
  gray_t.convertTo(t, CV_32F);
  gray_s.convertTo(s, CV_32F);  // once for all the planes
  const cv::Mat undistorted = UndistortedGrid(camera, t.size());
  cv::Mat below(t.size(), CV_32F, cv::Scalar(1e9)), other(t.size(), CV_32F, cv::Scalar(1e9));
  for (const PlaneHomography& plane : planes) {
    cv::Mat residual = cv::abs(WarpByPlane(s, plane.H, camera, t.size(), undistorted) - t);
    cv::blur(residual, residual, cv::Size(options.window, options.window));
    cv::Mat& best = plane.height < 0 ? below : other;
    best = cv::min(best, residual);
  }
  cv::Mat evidence = (other - below) / options.tau;
  evidence = cv::min(cv::max(evidence, 0.f), 1.f);
  if (options.smoothing > 1) {
    cv::blur(evidence, evidence, cv::Size(options.smoothing, options.smoothing));
    evidence = cv::min(cv::max(evidence, 0.f), 1.f);  // the filter's rounding
  }
  return evidence;
}

}  // namespace org::detect
