#include "calib/rig_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/ground_homography.h"

namespace org::calib {
namespace {

cv::Mat CanvasOf(const cv::Mat& image, const CameraModel& camera) {
  if (image.empty()) return cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(90, 90, 90));
  if (image.channels() == 1) {
    cv::Mat c;
    cv::cvtColor(image, c, cv::COLOR_GRAY2BGR);
    return c;
  }
  return image.clone();
}

cv::Point ToPoint(const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))); }

}  // namespace

cv::Mat DrawDrivePlot(const std::vector<Rigid3>& odometry_path, const std::vector<Rigid3>& refined_path,
                      const Rigid3& base_from_camera, const Rigid3& odom_from_target, int size) {
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<Eigen::Vector2d> all;
  for (const Rigid3& p : odometry_path) all.push_back(p.translation.head<2>());
  for (const Rigid3& p : refined_path) all.push_back(p.translation.head<2>());
  all.push_back(odom_from_target.translation.head<2>());
  if (all.empty()) return img;
  Eigen::Vector2d lo = all[0], hi = all[0];
  for (const auto& p : all) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double span = std::max((hi - lo).maxCoeff(), 0.5) * 1.2;
  const Eigen::Vector2d centre = (lo + hi) / 2;
  const double scale = size / span;
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(size / 2 + (p.x() - centre.x()) * scale),
                     static_cast<int>(size / 2 - (p.y() - centre.y()) * scale));
  };
  // Metre grid.
  for (double g = std::floor(centre.x() - span); g <= centre.x() + span; g += 1.0) {
    cv::line(img, px({g, centre.y() - span}), px({g, centre.y() + span}), cv::Scalar(225, 225, 225), 1);
  }
  for (double g = std::floor(centre.y() - span); g <= centre.y() + span; g += 1.0) {
    cv::line(img, px({centre.x() - span, g}), px({centre.x() + span, g}), cv::Scalar(225, 225, 225), 1);
  }
  auto path = [&](const std::vector<Rigid3>& poses, const cv::Scalar& colour) {
    for (size_t i = 1; i < poses.size(); ++i) {
      cv::line(img, px(poses[i - 1].translation.head<2>()), px(poses[i].translation.head<2>()), colour, 2, cv::LINE_AA);
    }
  };
  path(odometry_path, cv::Scalar(0, 140, 255));
  path(refined_path, cv::Scalar(200, 80, 0));
  for (size_t i = 0; i < refined_path.size(); i += std::max<size_t>(1, refined_path.size() / 40)) {
    const Rigid3 cam = refined_path[i] * base_from_camera;
    const Eigen::Vector3d ahead = cam * Eigen::Vector3d(0, 0, 0.15);
    cv::arrowedLine(img, px(cam.translation.head<2>()), px(ahead.head<2>()), cv::Scalar(60, 160, 60), 1, cv::LINE_AA);
  }
  cv::circle(img, px(odom_from_target.translation.head<2>()), 6, cv::Scalar(0, 0, 200), cv::FILLED);
  cv::putText(img, "odometry", {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 140, 255), 1, cv::LINE_AA);
  cv::putText(img, "refined base path", {10, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(200, 80, 0), 1, cv::LINE_AA);
  cv::putText(img, "camera optical axis", {10, 60}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(60, 160, 60), 1, cv::LINE_AA);
  cv::putText(img, "target origin (grid: 1 m)", {10, 80}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 200), 1, cv::LINE_AA);
  return img;
}

cv::Mat DrawGroundPairs(const cv::Mat& image_a, const cv::Mat& image_b, const CameraModel& camera,
                        const std::vector<GroundPointPair>& pairs, const Eigen::Matrix3d& H,
                        const std::vector<bool>& inlier, const std::vector<double>& residual_px) {
  cv::Mat a = CanvasOf(image_a, camera), b = CanvasOf(image_b, camera);
  if (b.rows != a.rows) cv::resize(b, b, cv::Size(b.cols * a.rows / b.rows, a.rows));
  cv::Mat out;
  cv::hconcat(a, b, out);
  const int offset = a.cols;
  const Eigen::Matrix3d Hinv = H.inverse();
  for (size_t i = 0; i < pairs.size(); ++i) {
    const bool in = i < inlier.size() ? inlier[i] : true;
    const cv::Scalar mark = in ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255);
    const Eigen::Vector2d pa = pairs[i].pixel_a, pb = pairs[i].pixel_b;
    // Transfers (distorted pixels) by the homography of undistorted pixels.
    const Eigen::Vector2d ta = camera.DistortPixel(ApplyHomography(H, camera.UndistortPixel(pa)));
    const Eigen::Vector2d tb = camera.DistortPixel(ApplyHomography(Hinv, camera.UndistortPixel(pb)));
    cv::circle(out, ToPoint(pa), 5, mark, 2, cv::LINE_AA);
    cv::circle(out, ToPoint(pb) + cv::Point(offset, 0), 5, mark, 2, cv::LINE_AA);
    cv::drawMarker(out, ToPoint(tb), cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 10, 1, cv::LINE_AA);
    cv::drawMarker(out, ToPoint(ta) + cv::Point(offset, 0), cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 10, 1, cv::LINE_AA);
    char label[64];
    std::snprintf(label, sizeof(label), "%zu: %.2f px%s", i + 1, i < residual_px.size() ? residual_px[i] : 0.0,
                  in ? "" : " (outlier)");
    cv::putText(out, label, ToPoint(pb) + cv::Point(offset + 8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, mark, 1, cv::LINE_AA);
    cv::putText(out, std::to_string(i + 1), ToPoint(pa) + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, mark, 1, cv::LINE_AA);
  }
  cv::putText(out, "circles: marked points; crosses: transferred by the fitted floor homography", {10, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

}  // namespace org::calib
