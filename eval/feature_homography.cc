#include "eval/feature_homography.h"

#include <chrono>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/ground_homography.h"
#include "core/stopwatch.h"

namespace org::eval {
namespace {

cv::Ptr<cv::Feature2D> MakeFeatures(const FeatureHomographyOptions& options) {
  if (options.features == FeatureType::kOrb) return cv::ORB::create(options.max_features);
  return cv::SIFT::create(options.max_features);
}

struct Keypoints {
  std::vector<cv::KeyPoint> points;
  cv::Mat descriptors;
};

Keypoints Detect(cv::Feature2D& detector, const cv::Mat& bgr, const cv::Mat& mask, double scale) {
  cv::Mat gray, small_mask;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = bgr;
  }
  small_mask = mask;
  if (scale != 1.0) {
    cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(mask, small_mask, gray.size(), 0, 0, cv::INTER_NEAREST);
  }
  Keypoints k;
  detector.detectAndCompute(gray, small_mask, k.points, k.descriptors);
  for (cv::KeyPoint& p : k.points) p.pt *= static_cast<float>(1.0 / scale);
  return k;
}

}  // namespace

bool FeatureHomographyOptions::Check(std::string* why) const {
  if (max_features < 10) *why = "max_features must be >= 10";
  else if (!(ratio > 0 && ratio <= 1)) *why = "ratio must be in (0, 1]";
  else if (!(ransac_threshold_px > 0)) *why = "ransac_threshold_px must be > 0";
  else if (min_inliers < 4) *why = "min_inliers must be >= 4";
  else if (max_width < 0) *why = "max_width must be >= 0";
  else if (!(lower_fraction > 0 && lower_fraction <= 1)) *why = "lower_fraction must be in (0, 1]";
  else if (!(max_floor_distance_m > 0)) *why = "max_floor_distance_m must be > 0";
  else return true;
  return false;
}

cv::Mat FloorRegionMask(cv::Size size, const FeatureHomographyOptions& options, const CameraModel* camera,
                        const GroundPlane* ground) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  if (camera == nullptr || ground == nullptr) {
    const int top = static_cast<int>(size.height * (1.0 - options.lower_fraction));
    mask.rowRange(top, size.height).setTo(255);
    return mask;
  }
  // The camera model is for its own width; scale to the image's.
  const CameraModel cam = camera->width > 0 && camera->width != size.width
                              ? camera->Scaled(static_cast<double>(size.width) / camera->width)
                              : *camera;
  for (int y = 0; y < size.height; y += 2) {
    uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; x += 2) {
      const std::optional<Eigen::Vector3d> hit = ground->IntersectRay(cam.Unproject(Eigen::Vector2d(x, y)));
      if (hit && hit->norm() < options.max_floor_distance_m) {
        row[x] = 255;
        if (x + 1 < size.width) row[x + 1] = 255;
      }
    }
    if (y + 1 < size.height) mask.row(y).copyTo(mask.row(y + 1));
  }
  return mask;
}

FeatureHomographyResult EstimateHomographyFromFeatures(const cv::Mat& bgr_t, const cv::Mat& bgr_s,
                                                       const FeatureHomographyOptions& options,
                                                       const CameraModel* camera, const GroundPlane* ground) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("feature homography options: " + why);
  ORG_CHECK(!bgr_t.empty() && bgr_t.size() == bgr_s.size()) << "need two images of the same size";
  const auto start = SteadyClock::now();
  FeatureHomographyResult result;
  auto finish = [&](const std::string& failure) {
    result.failure = failure;
    result.ok = failure.empty();
    result.milliseconds = MillisecondsSince(start);
    return result;
  };

  const cv::Mat mask = FloorRegionMask(bgr_t.size(), options, camera, ground);
  const double scale =
      options.max_width > 0 && bgr_t.cols > options.max_width ? static_cast<double>(options.max_width) / bgr_t.cols : 1.0;
  const cv::Ptr<cv::Feature2D> detector = MakeFeatures(options);
  const Keypoints kt = Detect(*detector, bgr_t, mask, scale);
  const Keypoints ks = Detect(*detector, bgr_s, mask, scale);
  result.keypoints_t = static_cast<int>(kt.points.size());
  result.keypoints_s = static_cast<int>(ks.points.size());
  if (kt.points.size() < 4 || ks.points.size() < 4) return finish("too few keypoints in the floor region");

  const int norm = options.features == FeatureType::kOrb ? cv::NORM_HAMMING : cv::NORM_L2;
  cv::BFMatcher matcher(norm);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(kt.descriptors, ks.descriptors, knn, 2);
  std::vector<cv::Point2f> pt, ps;
  for (const auto& m : knn) {
    if (m.size() < 2 || m[0].distance >= options.ratio * m[1].distance) continue;
    cv::Point2f a = kt.points[m[0].queryIdx].pt, b = ks.points[m[0].trainIdx].pt;
    if (camera != nullptr && camera->HasDistortion()) {
      const double f = camera->width > 0 ? static_cast<double>(bgr_t.cols) / camera->width : 1.0;
      const CameraModel cam = f != 1.0 ? camera->Scaled(f) : *camera;
      const Eigen::Vector2d ua = cam.UndistortPixel({a.x, a.y}), ub = cam.UndistortPixel({b.x, b.y});
      a = cv::Point2f(static_cast<float>(ua.x()), static_cast<float>(ua.y()));
      b = cv::Point2f(static_cast<float>(ub.x()), static_cast<float>(ub.y()));
    }
    pt.push_back(a);
    ps.push_back(b);
  }
  result.matches = static_cast<int>(pt.size());
  if (result.matches < options.min_inliers) return finish("too few matches after the ratio test (" + std::to_string(result.matches) + ")");

  cv::Mat inlier_mask;
  const cv::Mat H = cv::findHomography(pt, ps, cv::RANSAC, options.ransac_threshold_px, inlier_mask,
                                       options.ransac_max_iterations, options.ransac_confidence);
  if (H.empty()) return finish("RANSAC found no homography");
  result.inliers = cv::countNonZero(inlier_mask);
  if (result.inliers < options.min_inliers) return finish("too few RANSAC inliers (" + std::to_string(result.inliers) + ")");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) result.H(r, c) = H.at<double>(r, c);
  }
  if (!result.H.allFinite() || std::abs(result.H.determinant()) < 1e-12) return finish("degenerate homography");
  result.H /= result.H(2, 2);
  return finish("");
}

double HomographyDiscrepancy(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, cv::Size size, const cv::Mat& region,
                             int grid_step) {
  ORG_CHECK_GT(grid_step, 0) << "grid step";
  double sum = 0;
  long count = 0;
  for (int y = grid_step / 2; y < size.height; y += grid_step) {
    for (int x = grid_step / 2; x < size.width; x += grid_step) {
      if (!region.empty() && region.at<uint8_t>(y, x) == 0) continue;
      sum += (ApplyHomography(a, Eigen::Vector2d(x, y)) - ApplyHomography(b, Eigen::Vector2d(x, y))).norm();
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

}  // namespace org::eval
