#include "annotate/pair_homography.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace org::annotate {
namespace {

// True when the points span a 2D region: the smaller singular value of their
// centred coordinates is at least 1e-3 times the larger (not all on a line).
bool SpansPlane(const std::vector<cv::Point2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += Eigen::Vector2d(p.x, p.y);
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvalues();
  return ev(1) > 0.0 && std::sqrt(std::max(0.0, ev(0)) / ev(1)) >= 1e-3;
}

}  // namespace

bool PairHomographyOptions::Check(std::string* why) const {
  if (!(inlier_threshold_px > 0.0)) {
    *why = "inlier_threshold_px: expected > 0";
    return false;
  }
  return true;
}

std::optional<PairHomographyFit> FitPairHomography(const std::vector<GroundPointPair>& pairs, std::string* why,
                                                   const PairHomographyOptions& options) {
  std::string bad_options;
  ORG_CHECK(options.Check(&bad_options)) << bad_options;
  if (pairs.size() < 4) {
    if (why) *why = "a homography needs at least 4 pairs, got " + std::to_string(pairs.size());
    return std::nullopt;
  }
  std::vector<cv::Point2d> a, b;
  for (const GroundPointPair& p : pairs) {
    a.emplace_back(p.pixel_a.x(), p.pixel_a.y());
    b.emplace_back(p.pixel_b.x(), p.pixel_b.y());
  }
  if (!SpansPlane(a) || !SpansPlane(b)) {
    if (why) *why = "the points of a pair set lie on one line: a homography needs points spread over the floor";
    return std::nullopt;
  }
  cv::Mat h = cv::findHomography(a, b, 0);
  if (pairs.size() >= 5) {
    std::vector<uchar> mask;
    const cv::Mat robust = cv::findHomography(a, b, cv::RANSAC, options.inlier_threshold_px, mask);
    std::vector<cv::Point2d> ia, ib;
    for (size_t i = 0; i < mask.size(); ++i) {
      if (mask[i] == 0) continue;
      ia.push_back(a[i]);
      ib.push_back(b[i]);
    }
    // Refit on the inliers (least squares); keep the plain fit if RANSAC found too few.
    if (!robust.empty() && ia.size() >= 4) {
      const cv::Mat refit = cv::findHomography(ia, ib, 0);
      h = refit.empty() ? robust : refit;
    }
  }
  if (h.empty() || std::abs(h.at<double>(2, 2)) < 1e-12) {
    if (why) *why = "the pairs do not determine a homography (points collinear or repeated?)";
    return std::nullopt;
  }
  PairHomographyFit fit;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) fit.b_from_a(r, c) = h.at<double>(r, c) / h.at<double>(2, 2);
  }
  double sum = 0.0;
  for (const GroundPointPair& p : pairs) {
    const Eigen::Vector3d q = fit.b_from_a * p.pixel_a.homogeneous();
    const double e = std::abs(q.z()) < 1e-12 ? INFINITY : (q.hnormalized() - p.pixel_b).norm();
    fit.transfer_errors.push_back(e);
    fit.inliers.push_back(e <= options.inlier_threshold_px);
    sum += e * e;
  }
  fit.rms = std::sqrt(sum / static_cast<double>(pairs.size()));
  if (!std::isfinite(fit.rms)) {
    if (why) *why = "the fitted homography maps a point to infinity";
    return std::nullopt;
  }
  return fit;
}

}  // namespace org::annotate
