#pragma once

// The ground-pairs page's check of the clicks: the homography between the
// two images fitted to the pairs so far, and each pair's transfer error.
//
// Floor points seen from two poses are related by a plane homography
// x_b ~ H x_a (formats.md s.4; distortion ignored here, which is enough to
// make a bad click stand out). With 4 pairs H is the exact DLT solution
// (every error is ~0: nothing can be checked yet). From 5 pairs on, H is
// fitted robustly so that one bad click cannot drag it along: RANSAC
// (cv::findHomography) with `inlier_threshold_px`, then a least-squares
// refit on the inliers. Pair i's transfer error is
// |pi(H [ua va 1]^T) - (ub, vb)| in pixels of image b, for every pair,
// inlier or not, so a bad click shows a large error.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "capture/dataset/ground_pairs.h"

namespace org::annotate {

struct PairHomographyFit {
  Eigen::Matrix3d b_from_a = Eigen::Matrix3d::Identity();  // H, scaled so H(2,2) = 1
  std::vector<double> transfer_errors;                     // pixels, one per pair
  double rms = 0.0;                                        // of transfer_errors
  std::vector<bool> inliers;                               // error <= inlier_threshold_px
};

struct PairHomographyOptions {
  // RANSAC's inlier threshold (pixels in image b) from 5 pairs on.
  double inlier_threshold_px = 3.0;

  bool Check(std::string* why) const;
};

// Needs >= 4 pairs; nullopt (reason in *why) with fewer or a degenerate set
// (e.g. three collinear points).
std::optional<PairHomographyFit> FitPairHomography(const std::vector<GroundPointPair>& pairs,
                                                   std::string* why = nullptr,
                                                   const PairHomographyOptions& options = {});

}  // namespace org::annotate
