#include "calib/ground_from_pairs.h"

#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>
#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "core/fixed_format.h"

namespace org::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Spread of 2D points across their principal line relative to along it.
double SpreadRatio(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const double big = std::max(eig.eigenvalues()(1), 1e-300);
  return std::sqrt(std::max(eig.eigenvalues()(0), 0.0) / big);
}

void CheckNotCollinear(const std::vector<Eigen::Vector2d>& points, const std::string& image,
                       const GroundFromPairsOptions& options) {
  const double ratio = SpreadRatio(points);
  if (ratio < options.min_spread_ratio) {
    throw Error("ground pairs: the points in " + image + " are collinear (spread across their line " +
                FormatFixed(ratio, 4) + " of the spread along it, need >= " + FormatFixed(options.min_spread_ratio, 4) +
                "): mark floor points that span an area, not a line");
  }
  if (points.size() != 4) return;
  // With exactly 4 points no three may be collinear either.
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      for (int k = j + 1; k < 4; ++k) {
        const Eigen::Vector2d u = points[j] - points[i], v = points[k] - points[i];
        const double area2 = std::abs(u.x() * v.y() - u.y() * v.x());
        const double scale = std::max({u.squaredNorm(), v.squaredNorm(), (points[k] - points[j]).squaredNorm()});
        if (area2 < options.min_spread_ratio * scale) {
          throw Error("ground pairs: pairs " + std::to_string(i + 1) + ", " + std::to_string(j + 1) + " and " +
                      std::to_string(k + 1) + " are collinear in " + image +
                      "; with exactly 4 pairs no three may lie on a line");
        }
      }
    }
  }
}

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d d = a * b.transpose();
  const double c = std::clamp((d.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

double VectorAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

Eigen::Matrix3d PlaneHomographyNormalized(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                          const Eigen::Vector3d& n, double d) {
  return R - t * n.transpose() / d;
}

// Forward transfer a -> b in undistorted pixels for fixed motion (R, t), as a
// function of the plane (n, d): fx, fy * (h(G ray_a) - ray_b), G = R - t n^T / d.
template <typename T>
void ForwardTransfer(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& ray_a,
                     const Eigen::Vector3d& ray_b, double fx, double fy, const T* n_ptr, const T* d_ptr, T* out) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  const Vec3 n(n_ptr[0], n_ptr[1], n_ptr[2]);
  const Mat3 G = R.cast<T>() - t.cast<T>() * n.transpose() / d_ptr[0];
  const Vec3 fb = G * ray_a.cast<T>();
  out[0] = T(fx) * (fb.x() / fb.z() - T(ray_b.x() / ray_b.z()));
  out[1] = T(fy) * (fb.y() / fb.z() - T(ray_b.y() / ray_b.z()));
}

// The forward transfer residual of one pair, whitened by the covariance the
// marking noise gives it (`whiten` = L^-1 with L L^T = A A^T, see the header).
struct WhitenedTransferResidual {
  WhitenedTransferResidual(const Eigen::Vector3d& ray_a, const Eigen::Vector3d& ray_b, const Eigen::Matrix3d& R,
                           const Eigen::Vector3d& t, double fx, double fy, const Eigen::Matrix2d& whiten)
      : ray_a(ray_a), ray_b(ray_b), R(R), t(t), fx(fx), fy(fy), whiten(whiten) {}

  template <typename T>
  bool operator()(const T* n_ptr, const T* d_ptr, T* residual) const {
    T e[2];
    ForwardTransfer(R, t, ray_a, ray_b, fx, fy, n_ptr, d_ptr, e);
    residual[0] = T(whiten(0, 0)) * e[0] + T(whiten(0, 1)) * e[1];
    residual[1] = T(whiten(1, 0)) * e[0] + T(whiten(1, 1)) * e[1];
    return true;
  }

  Eigen::Vector3d ray_a, ray_b;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double fx, fy;
  Eigen::Matrix2d whiten;
};

// Whitening of pair i's forward residual at plane (n, d): A = d r / d(marked
// pixels a, b) by central differences through the camera's undistortion;
// returns L^-1 with L L^T = A A^T.
Eigen::Matrix2d TransferWhitening(const CameraModel& camera, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                  const GroundPointPair& pair, const Eigen::Vector3d& n, double d) {
  const double h = 1e-3;  // px
  Eigen::Matrix<double, 2, 4> A;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d r[2];
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector2d pa = pair.pixel_a, pb = pair.pixel_b;
      const double step = side == 0 ? h : -h;
      if (k < 2) pa(k) += step; else pb(k - 2) += step;
      ForwardTransfer(R, t, camera.Unproject(pa), camera.Unproject(pb), camera.fx, camera.fy, n.data(), &d,
                      r[side].data());
    }
    A.col(k) = (r[0] - r[1]) / (2 * h);
  }
  const Eigen::Matrix2d S = A * A.transpose();
  const Eigen::Matrix2d L = S.llt().matrixL();
  return L.inverse();
}

// n perturbed in its tangent plane: normalize(n + a e1 + b e2).
Eigen::Vector3d TangentBasis(const Eigen::Vector3d& n, int k) {
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = n.cross(helper).normalized();
  return k == 0 ? e1 : Eigen::Vector3d(n.cross(e1));
}

std::vector<HomographyDecomposition> Decompose(const Eigen::Matrix3d& H_px, const Eigen::Matrix3d& K,
                                               const std::vector<Eigen::Vector2d>& norm_a,
                                               const std::vector<Eigen::Vector2d>& norm_b) {
  cv::Mat Hcv, Kcv;
  cv::eigen2cv(H_px, Hcv);
  cv::eigen2cv(K, Kcv);
  std::vector<cv::Mat> Rs, ts, ns;
  cv::decomposeHomographyMat(Hcv, Kcv, Rs, ts, ns);
  // The visibility filter wants normalised, undistorted CV_32FC2 points.
  cv::Mat before(static_cast<int>(norm_a.size()), 1, CV_32FC2), after(static_cast<int>(norm_b.size()), 1, CV_32FC2);
  for (size_t i = 0; i < norm_a.size(); ++i) {
    before.at<cv::Vec2f>(static_cast<int>(i)) = cv::Vec2f(static_cast<float>(norm_a[i].x()), static_cast<float>(norm_a[i].y()));
    after.at<cv::Vec2f>(static_cast<int>(i)) = cv::Vec2f(static_cast<float>(norm_b[i].x()), static_cast<float>(norm_b[i].y()));
  }
  std::vector<int> visible;
  if (!Rs.empty()) cv::filterHomographyDecompByVisibleRefpoints(Rs, ns, before, after, visible);
  std::vector<HomographyDecomposition> out;
  for (size_t i = 0; i < Rs.size(); ++i) {
    HomographyDecomposition dec;
    cv::cv2eigen(Rs[i], dec.rotation);
    Eigen::Vector3d t, n;
    cv::cv2eigen(ts[i], t);
    cv::cv2eigen(ns[i], n);
    // OpenCV: H = R + t n_cv^T with n_cv . X = d (pointing away from the
    // camera, to the floor). Ours: G = R - (t/d) n^T with n = -n_cv (up).
    dec.translation_over_distance = t;
    dec.normal = -n.normalized();
    dec.visible = std::find(visible.begin(), visible.end(), static_cast<int>(i)) != visible.end();
    out.push_back(dec);
  }
  return out;
}

std::vector<Eigen::Matrix2d> Whitenings(const GroundFromPairsInput& input, const Eigen::Matrix3d& R,
                                        const Eigen::Vector3d& t, const GroundPlane& plane,
                                        const std::vector<bool>& inlier) {
  std::vector<Eigen::Matrix2d> w(input.pairs.size(), Eigen::Matrix2d::Identity());
  for (size_t i = 0; i < input.pairs.size(); ++i) {
    if (inlier[i]) w[i] = TransferWhitening(input.camera, R, t, input.pairs[i], plane.normal, plane.distance);
  }
  return w;
}

// Step 6: Ceres over n (unit sphere) and d, whitened forward transfer error
// with a Huber loss; the whitening is computed at the start and once more at
// the first solution. False (with a warning) when Ceres fails.
bool RefinePlane(const GroundFromPairsInput& input, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                 const GroundFromPairsOptions& options, GroundPlane* plane, GroundFromPairsResult* result) {
  for (int round = 0; round < 2; ++round) {
    const std::vector<Eigen::Matrix2d> whiten = Whitenings(input, R, t, *plane, result->inlier);
    double n_param[3] = {plane->normal.x(), plane->normal.y(), plane->normal.z()};
    double d_param[1] = {plane->distance};
    ceres::Problem problem;
    for (size_t i = 0; i < input.pairs.size(); ++i) {
      if (!result->inlier[i]) continue;
      auto* cost = new ceres::AutoDiffCostFunction<WhitenedTransferResidual, 2, 3, 1>(new WhitenedTransferResidual(
          input.camera.Unproject(input.pairs[i].pixel_a), input.camera.Unproject(input.pairs[i].pixel_b), R, t,
          input.camera.fx, input.camera.fy, whiten[i]));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_px), n_param, d_param);
    }
    problem.SetManifold(n_param, new ceres::SphereManifold<3>());
    problem.SetParameterLowerBound(d_param, 0, 1e-6);
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = 100;
    solver_options.function_tolerance = 1e-14;
    solver_options.parameter_tolerance = 1e-14;
    solver_options.gradient_tolerance = 1e-16;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      result->warnings.push_back("refinement of n and d failed (" + summary.message + "); kept the decomposition");
      return false;
    }
    plane->normal = Eigen::Vector3d(n_param[0], n_param[1], n_param[2]).normalized();
    plane->distance = d_param[0];
  }
  result->refined = true;
  return true;
}

// Marks RANSAC outliers whose forward transfer error under the refined plane
// is within the RANSAC threshold as inliers again; true when any changed.
bool ReadmitPairs(const GroundFromPairsInput& input, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                  const GroundPlane& plane, const GroundFromPairsOptions& options, GroundFromPairsResult* result) {
  bool changed = false;
  for (size_t i = 0; i < input.pairs.size(); ++i) {
    if (result->inlier[i]) continue;
    Eigen::Vector2d e;
    ForwardTransfer(R, t, input.camera.Unproject(input.pairs[i].pixel_a), input.camera.Unproject(input.pairs[i].pixel_b),
                    input.camera.fx, input.camera.fy, plane.normal.data(), &plane.distance, e.data());
    if (e.norm() <= options.ransac_threshold_px) {
      result->inlier[i] = true;
      ++result->num_inliers;
      changed = true;
    }
  }
  return changed;
}

// Step 7: pixel noise from the whitened residuals with 2 N - 3 degrees of
// freedom, and the first-order covariance of (n, d), by numerical Jacobians
// in n's tangent plane. Leaves the sigmas at -1 when J^T J is singular.
void EstimatePlaneSigma(const GroundFromPairsInput& input, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                        const GroundPlane& plane, GroundFromPairsResult* result) {
  const std::vector<Eigen::Matrix2d> whiten = Whitenings(input, R, t, plane, result->inlier);
  std::vector<size_t> used;
  for (size_t i = 0; i < input.pairs.size(); ++i) {
    if (result->inlier[i]) used.push_back(i);
  }
  const int dof = 2 * static_cast<int>(used.size()) - 3;
  if (dof < 1) return;
  auto residuals = [&](const Eigen::Vector3d& delta) {
    const Eigen::Vector3d n =
        (plane.normal + delta(0) * TangentBasis(plane.normal, 0) + delta(1) * TangentBasis(plane.normal, 1)).normalized();
    const double d = plane.distance * (1 + delta(2));
    Eigen::VectorXd r(2 * used.size());
    for (size_t k = 0; k < used.size(); ++k) {
      const GroundPointPair& p = input.pairs[used[k]];
      Eigen::Vector2d e;
      ForwardTransfer(R, t, input.camera.Unproject(p.pixel_a), input.camera.Unproject(p.pixel_b), input.camera.fx,
                      input.camera.fy, n.data(), &d, e.data());
      r.segment<2>(2 * k) = whiten[used[k]] * e;
    }
    return r;
  };
  const Eigen::VectorXd r0 = residuals(Eigen::Vector3d::Zero());
  Eigen::MatrixXd J(r0.size(), 3);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step(k) = h;
    J.col(k) = (residuals(step) - residuals(-step)) / (2 * h);
  }
  J.col(2) /= plane.distance;  // delta(2) is relative: d = d0 (1 + delta)
  const Eigen::Matrix3d info = J.transpose() * J;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(info);
  if (!(eig.eigenvalues()(0) > 1e-12 * std::max(1.0, eig.eigenvalues()(2)))) {
    result->warnings.push_back("the pairs do not determine n and d (singular information matrix); no sigma");
    return;
  }
  const double s2 = r0.squaredNorm() / dof;
  const Eigen::Matrix3d cov = s2 * info.inverse();
  result->pixel_sigma_px = std::sqrt(s2);
  result->sigma_dof = dof;
  result->normal_sigma_deg = std::sqrt(std::max(0.0, cov(0, 0) + cov(1, 1))) * kRadToDeg;
  result->distance_sigma_m = std::sqrt(std::max(0.0, cov(2, 2)));
}

}  // namespace

bool GroundFromPairsOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(ransac_threshold_px > 0)) return fail("ransac_threshold_px must be > 0");
  if (ransac_iterations < 1) return fail("ransac_iterations must be >= 1");
  if (!(min_translation_m >= 0)) return fail("min_translation_m must be >= 0");
  if (!(min_translation_over_distance >= 0)) return fail("min_translation_over_distance must be >= 0");
  if (!(max_rotation_disagreement_deg > 0) || !(max_translation_angle_deg > 0)) {
    return fail("max_rotation_disagreement_deg and max_translation_angle_deg must be > 0");
  }
  if (!(min_spread_ratio >= 0 && min_spread_ratio < 1)) return fail("min_spread_ratio must be in [0, 1)");
  if (!(huber_px > 0)) return fail("huber_px must be > 0");
  if (!(prior_normal.norm() > 0.5)) return fail("prior_normal must be a non-zero direction");
  return true;
}

double SymmetricTransferError(const Eigen::Matrix3d& H, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d fa = (H * a.homogeneous()).hnormalized();
  const Eigen::Vector2d bb = (H.inverse() * b.homogeneous()).hnormalized();
  return std::sqrt(((fa - b).squaredNorm() + (bb - a).squaredNorm()) / 2.0);
}

GroundFromPairsResult EstimateGroundFromPairs(const GroundFromPairsInput& input, const GroundFromPairsOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("ground from pairs: " + why);
  const std::string cam_problem = input.camera.Validate();
  if (!cam_problem.empty()) throw Error("ground from pairs: camera: " + cam_problem);
  const size_t n = input.pairs.size();
  if (n < 4) {
    throw Error("ground pairs: need at least 4 floor point pairs for a homography, got " + std::to_string(n));
  }
  if (input.cam_b_from_cam_a && input.cam_b_from_cam_a->translation.norm() < options.min_translation_m) {
    throw Error("ground pairs: the two robot poses are the same (camera moved " +
                FormatFixed(input.cam_b_from_cam_a->translation.norm() * 1000, 1) + " mm, need >= " +
                FormatFixed(options.min_translation_m * 1000, 1) +
                " mm): the floor cannot be recovered from pairs at identical poses; drive the robot between the two images");
  }

  const Eigen::Matrix3d K = input.camera.K();
  std::vector<Eigen::Vector2d> norm_a, norm_b;
  std::vector<cv::Point2d> px_a, px_b;
  for (const GroundPointPair& p : input.pairs) {
    const Eigen::Vector3d ra = input.camera.Unproject(p.pixel_a), rb = input.camera.Unproject(p.pixel_b);
    norm_a.emplace_back(ra.x(), ra.y());
    norm_b.emplace_back(rb.x(), rb.y());
    const Eigen::Vector3d ua = K * ra, ub = K * rb;
    px_a.emplace_back(ua.x(), ua.y());
    px_b.emplace_back(ub.x(), ub.y());
  }
  CheckNotCollinear(norm_a, "image a", options);
  CheckNotCollinear(norm_b, "image b", options);

  GroundFromPairsResult result;
  result.inlier.assign(n, true);
  // 2. Homography (undistorted pixels a -> b).
  cv::Mat H;
  if (n > 4) {
    cv::Mat mask;
    H = cv::findHomography(px_a, px_b, cv::RANSAC, options.ransac_threshold_px, mask, options.ransac_iterations, 0.999);
    if (H.empty()) throw Error("ground pairs: RANSAC found no homography consistent with 4 or more pairs");
    std::vector<cv::Point2d> in_a, in_b;
    for (size_t i = 0; i < n; ++i) {
      result.inlier[i] = mask.at<uchar>(static_cast<int>(i)) != 0;
      if (result.inlier[i]) {
        in_a.push_back(px_a[i]);
        in_b.push_back(px_b[i]);
      }
    }
    if (in_a.size() < 4) throw Error("ground pairs: fewer than 4 pairs agree with one homography");
    cv::Mat refit = cv::findHomography(in_a, in_b, 0);
    if (!refit.empty()) {
      // RANSAC's mask comes from a 4-point model; classify again with the
      // least-squares fit of its inliers (a noisy minimal sample can leave
      // good pairs just above the threshold), and fit once more.
      Eigen::Matrix3d Hr;
      cv::cv2eigen(refit, Hr);
      std::vector<cv::Point2d> re_a, re_b;
      std::vector<bool> re_inlier(n);
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d pa(px_a[i].x, px_a[i].y), pb(px_b[i].x, px_b[i].y);
        re_inlier[i] = ((Hr * pa.homogeneous()).hnormalized() - pb).norm() <= options.ransac_threshold_px;
        if (re_inlier[i]) {
          re_a.push_back(px_a[i]);
          re_b.push_back(px_b[i]);
        }
      }
      if (re_a.size() >= in_a.size()) {
        const cv::Mat again = cv::findHomography(re_a, re_b, 0);
        if (!again.empty()) {
          refit = again;
          result.inlier = re_inlier;
        }
      }
      H = refit;
    }
  } else {
    H = cv::findHomography(px_a, px_b, 0);
    if (H.empty()) throw Error("ground pairs: the 4 pairs do not define a homography (degenerate configuration)");
  }
  Eigen::Matrix3d H_px;
  cv::cv2eigen(H, H_px);
  result.num_inliers = static_cast<int>(std::count(result.inlier.begin(), result.inlier.end(), true));

  // 3. Decompositions, visibility.
  std::vector<Eigen::Vector2d> in_norm_a, in_norm_b;
  for (size_t i = 0; i < n; ++i) {
    if (!result.inlier[i]) continue;
    in_norm_a.push_back(norm_a[i]);
    in_norm_b.push_back(norm_b[i]);
  }
  result.decompositions = Decompose(H_px, K, in_norm_a, in_norm_b);
  double max_t = 0;
  for (const auto& dec : result.decompositions) max_t = std::max(max_t, dec.translation_over_distance.norm());
  if (result.decompositions.empty() || max_t < options.min_translation_over_distance) {
    throw Error("ground pairs: the homography is a near-pure rotation (|t|/d = " + FormatFixed(max_t, 5) +
                "): the floor normal cannot be recovered; the robot must translate between the two images");
  }
  std::vector<int> candidates;
  for (size_t i = 0; i < result.decompositions.size(); ++i) {
    if (result.decompositions[i].visible) candidates.push_back(static_cast<int>(i));
  }
  if (candidates.empty()) {
    result.warnings.push_back("no decomposition keeps every point in front of both cameras; choosing among all");
    for (size_t i = 0; i < result.decompositions.size(); ++i) candidates.push_back(static_cast<int>(i));
  }

  // 4. Selection.
  const size_t num_visible = candidates.size();
  if (input.cam_b_from_cam_a) {
    const Eigen::Matrix3d R_known = input.cam_b_from_cam_a->RotationMatrix();
    const Eigen::Vector3d t_known = input.cam_b_from_cam_a->translation;
    double best = 1e300;
    for (int c : candidates) {
      HomographyDecomposition& dec = result.decompositions[c];
      dec.rotation_error_deg = RotationAngleDeg(dec.rotation, R_known);
      dec.translation_angle_deg = VectorAngleDeg(dec.translation_over_distance, t_known);
      const double score = dec.rotation_error_deg / options.max_rotation_disagreement_deg +
                           dec.translation_angle_deg / options.max_translation_angle_deg;
      if (score < best) {
        best = score;
        result.chosen = c;
      }
    }
    const HomographyDecomposition& dec = result.decompositions[result.chosen];
    if (dec.rotation_error_deg > options.max_rotation_disagreement_deg ||
        dec.translation_angle_deg > options.max_translation_angle_deg) {
      throw Error("ground pairs: no decomposition of the homography agrees with the odometry (best: rotation off by " +
                  FormatFixed(dec.rotation_error_deg, 2) + " deg, translation direction off by " +
                  FormatFixed(dec.translation_angle_deg, 1) + " deg); check pose_a/pose_b, T_base_camera and the pairs");
    }
    result.selection = std::to_string(result.decompositions.size()) + " decompositions, " +
                       std::to_string(num_visible) + " with the points in front of both cameras; chose the one agreeing with odometry (rotation " +
                       FormatFixed(dec.rotation_error_deg, 2) + " deg, translation direction " +
                       FormatFixed(dec.translation_angle_deg, 1) + " deg off)";
    // Planar robot: the camera's rotation axis is the floor normal.
    const Eigen::AngleAxisd aa{Eigen::Matrix3d(R_known)};
    if (aa.angle() > 2.0 / kRadToDeg) {
      const double axis_deg = std::min(VectorAngleDeg(aa.axis(), dec.normal), VectorAngleDeg(-aa.axis(), dec.normal));
      if (axis_deg > 10.0) {
        result.warnings.push_back("the rotation axis of the odometry motion is " + FormatFixed(axis_deg, 1) +
                                  " deg from the estimated floor normal (a planar robot has them parallel)");
      }
    }
  } else {
    double best = -2;
    const Eigen::Vector3d prior = options.prior_normal.normalized();
    for (int c : candidates) {
      const double cosine = result.decompositions[c].normal.dot(prior);
      if (cosine > best) {
        best = cosine;
        result.chosen = c;
      }
    }
    result.selection = std::to_string(result.decompositions.size()) + " decompositions, " +
                       std::to_string(num_visible) +
                       " with the points in front of both cameras; no robot poses given, so chose by the stated "
                       "assumption that the floor normal is the one closest to (" +
                       FormatFixed(prior.x(), 2) + ", " + FormatFixed(prior.y(), 2) + ", " + FormatFixed(prior.z(), 2) +
                       ") in the camera frame (camera looking ahead, image y down)";
  }
  const HomographyDecomposition& chosen = result.decompositions[result.chosen];

  // 5. Distance.
  GroundPlane plane;
  plane.normal = chosen.normal;
  if (input.cam_b_from_cam_a) {
    const Eigen::Vector3d t_known = input.cam_b_from_cam_a->translation;
    const double proj = t_known.dot(chosen.translation_over_distance);
    if (!(proj > 0)) throw Error("ground pairs: the homography's translation points against the odometry's");
    plane.distance = t_known.squaredNorm() / proj;
    result.distance_from_motion = true;
  } else if (input.known_distance) {
    plane.distance = *input.known_distance;
    result.warnings.push_back("no robot poses in the pairs file: d (camera height) is the given " +
                              FormatFixed(plane.distance, 4) + " m, not measured");
  } else {
    throw Error("ground pairs: the camera height d cannot be recovered without the two robot poses (pose_a, pose_b); "
                "give them in the pairs file or pass the measured height (--camera-height)");
  }

  // 6. Refinement of n and d with the motion fixed; 7. sigma.
  Eigen::Matrix3d G_final;
  if (input.cam_b_from_cam_a && options.refine) {
    const Eigen::Matrix3d R = input.cam_b_from_cam_a->RotationMatrix();
    const Eigen::Vector3d t = input.cam_b_from_cam_a->translation;
    bool ok = RefinePlane(input, R, t, options, &plane, &result);
    // RANSAC judged the pairs by an 8-parameter homography fitted to few
    // points; the plane model (3 parameters) may take back pairs it dropped.
    if (ok && ReadmitPairs(input, R, t, plane, options, &result)) ok = RefinePlane(input, R, t, options, &plane, &result);
    if (ok) EstimatePlaneSigma(input, R, t, plane, &result);
    G_final = PlaneHomographyNormalized(R, t, plane.normal, plane.distance);
  } else {
    G_final = K.inverse() * H_px * K;
  }
  if (result.num_inliers < static_cast<int>(n)) {
    result.warnings.push_back(std::to_string(n - result.num_inliers) + " of " + std::to_string(n) +
                              " pairs are outliers (transfer error > " + FormatFixed(options.ransac_threshold_px, 1) +
                              " px) and were left out");
  }
  result.ground = plane;
  result.homography = K * G_final * K.inverse();
  result.homography /= result.homography(2, 2);

  // Residuals per pair (undistorted pixels) and RMS over inliers.
  double sum = 0;
  result.residual_px.resize(n);
  for (size_t i = 0; i < n; ++i) {
    result.residual_px[i] = SymmetricTransferError(result.homography, Eigen::Vector2d(px_a[i].x, px_a[i].y),
                                                   Eigen::Vector2d(px_b[i].x, px_b[i].y));
    if (result.inlier[i]) sum += result.residual_px[i] * result.residual_px[i];
  }
  result.rms_px = std::sqrt(sum / std::max(1, result.num_inliers));
  const std::string problem = result.ground.Validate();
  if (!problem.empty()) throw Error("ground pairs: the estimated plane is invalid: " + problem);
  return result;
}

}  // namespace org::calib
