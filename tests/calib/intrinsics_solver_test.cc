#include "calib/intrinsics_solver.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "calib/synthetic_views.h"
#include "capture/dataset/calibration_target.h"
#include "core/error.h"

namespace org::calib {
namespace {

CalibrationTarget Grid() { return SyntheticAprilgrid(); }
CameraModel TrueRadtan() { return SyntheticCamera(CameraModelType::kPinholeRadtan); }
CameraModel TrueEquidistant() { return SyntheticCamera(CameraModelType::kPinholeEquidistant); }

std::vector<TargetView> Views(const CameraModel& camera, double noise_px, unsigned seed, int n = 20) {
  SyntheticViewOptions o;
  o.num_views = n;
  o.seed = seed;
  o.look_at_jitter = 0.7;  // the board reaches the image corners
  o.max_tilt_deg = 45;
  return SyntheticTargetViews(Grid(), camera, o, noise_px, seed + 100);
}

// Largest difference of the two distortion mappings, in pixels of the true
// focal length, over the normalised points where the views saw corners (the
// region the data determine; beyond it the polynomial is extrapolated).
// Separates the distortion from K (whose errors are checked on their own).
double MaxDistortionDifference(const CameraModel& truth, const CameraModel& estimate,
                               const std::vector<TargetView>& views) {
  double worst = 0;
  for (const TargetView& v : views) {
    for (const CornerObservation& c : v.corners) {
      const Eigen::Vector3d ray = truth.Unproject(c.pixel);
      const Eigen::Vector2d n(ray.x(), ray.y());
      const Eigen::Vector2d d = estimate.Distort(n) - truth.Distort(n);
      worst = std::max(worst, std::hypot(truth.fx * d.x(), truth.fy * d.y()));
    }
  }
  return worst;
}

void ExpectRecovers(const CameraModel& truth, const IntrinsicsSolverOptions& options) {
  const std::vector<TargetView> views = Views(truth, 0.05, 3, 40);
  const IntrinsicsSolution s = SolveIntrinsics(views, truth.width, truth.height, options);
  EXPECT_EQ(s.init_method, ZhangMethod::kFull);
  EXPECT_NEAR(s.camera.fx, truth.fx, 1e-3 * truth.fx);
  EXPECT_NEAR(s.camera.fy, truth.fy, 1e-3 * truth.fy);
  EXPECT_NEAR(s.camera.cx, truth.cx, 0.5);
  EXPECT_NEAR(s.camera.cy, truth.cy, 0.5);
  EXPECT_LT(MaxDistortionDifference(truth, s.camera, views), 0.1);
  // The noise was 0.05 px per axis: the RMS of the 2D error is ~0.07 px.
  EXPECT_NEAR(s.rms_px, 0.05 * std::sqrt(2.0), 0.015);
  ASSERT_TRUE(s.covariance_ok);
  ASSERT_EQ(s.sigmas.size(), s.parameters.size());
  const double truth_k[4] = {truth.fx, truth.fy, truth.cx, truth.cy};
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(s.sigmas[i], 0);
    EXPECT_LT(std::abs(s.parameters[i] - truth_k[i]), 4 * s.sigmas[i]) << s.parameter_names[i];
  }
  EXPECT_EQ(s.num_views_used, static_cast<int>(views.size()));
}

TEST(IntrinsicsSolver, RecoversRadtan) {
  IntrinsicsSolverOptions o;
  ExpectRecovers(TrueRadtan(), o);
}

TEST(IntrinsicsSolver, RecoversEquidistant) {
  IntrinsicsSolverOptions o;
  o.model = CameraModelType::kPinholeEquidistant;
  ExpectRecovers(TrueEquidistant(), o);
}

TEST(IntrinsicsSolver, SigmaCoversTrueErrorOverSeeds) {
  // Over several noise draws, |error| < 2 sigma should hold most of the time.
  const CameraModel truth = TrueRadtan();
  int covered = 0, total = 0;
  for (unsigned seed = 10; seed < 16; ++seed) {
    const IntrinsicsSolution s = SolveIntrinsics(Views(truth, 0.3, seed, 12), truth.width, truth.height, {});
    ASSERT_TRUE(s.covariance_ok);
    const double t[4] = {truth.fx, truth.fy, truth.cx, truth.cy};
    for (int i = 0; i < 4; ++i, ++total) covered += std::abs(s.parameters[i] - t[i]) < 2 * s.sigmas[i];
  }
  EXPECT_GE(covered, total * 3 / 4) << covered << " of " << total;
}

TEST(IntrinsicsSolver, RejectsCorruptedCornersAndReportsThem) {
  const CameraModel truth = TrueRadtan();
  std::vector<TargetView> views = Views(truth, 0.1, 5);
  int corrupted = 0;
  views[2].corners[3].pixel += Eigen::Vector2d(6, -4);
  views[7].corners[10].pixel += Eigen::Vector2d(-5, 5);
  views[7].corners[11].pixel += Eigen::Vector2d(8, 0);
  corrupted = 3;
  const IntrinsicsSolution s = SolveIntrinsics(views, truth.width, truth.height, {});
  EXPECT_GE(s.num_rejected, corrupted);
  EXPECT_LE(s.num_rejected, corrupted + 10);
  EXPECT_GE(s.views[2].num_rejected, 1);
  EXPECT_GE(s.views[7].num_rejected, 2);
  for (const CornerResidual& r : s.residuals) {
    if (r.view == 7 && (r.corner == 10 || r.corner == 11)) {
      EXPECT_FALSE(r.inlier);
    }
  }
  EXPECT_NEAR(s.camera.fx, truth.fx, 1e-3 * truth.fx);
  EXPECT_LT(s.rms_px, 0.2);
}

TEST(IntrinsicsSolver, DropsViewsWithTooFewCorners) {
  const CameraModel truth = TrueRadtan();
  std::vector<TargetView> views = Views(truth, 0.1, 6, 8);
  views[1].corners.resize(3);
  const IntrinsicsSolution s = SolveIntrinsics(views, truth.width, truth.height, {});
  EXPECT_FALSE(s.views[1].used);
  EXPECT_NE(s.views[1].drop_reason.find("only 3 corners"), std::string::npos);
  EXPECT_EQ(s.num_views_used, 7);
}

TEST(IntrinsicsSolver, NoUsableViewIsAnError) {
  std::vector<TargetView> views(2);
  EXPECT_THROW(SolveIntrinsics(views, 640, 480, {}), Error);
}

TEST(ZhangInitialization, DegenerateViewsNeverGiveNaN) {
  // Fronto-parallel views only: Zhang's system is degenerate.
  const CameraModel truth = TrueRadtan();
  const CalibrationTarget target = Grid();
  std::mt19937 rng(1);
  std::vector<TargetView> views;
  for (int i = 0; i < 4; ++i) {
    const Rigid3 pose = LookAtTarget(Eigen::Vector3d(0.2 + 0.01 * i, 0.15, 0.5), Eigen::Vector3d(0.2 + 0.01 * i, 0.15, 0), 0);
    views.push_back(ProjectTargetView(target, truth, pose, 0.0, &rng));
  }
  const ZhangInitialization init = InitializeIntrinsicsZhang(views, truth.width, truth.height, truth.type, 4);
  EXPECT_NE(init.method, ZhangMethod::kFull);
  EXPECT_FALSE(init.warnings.empty());
  EXPECT_TRUE(std::isfinite(init.camera.fx) && init.camera.fx > 0);
  EXPECT_TRUE(std::isfinite(init.camera.fy) && init.camera.fy > 0);
  EXPECT_TRUE(std::isfinite(init.camera.cx) && std::isfinite(init.camera.cy));
}

TEST(ZhangInitialization, SingleViewUsesCentredPrincipalPoint) {
  CameraModel truth = TrueRadtan();
  truth.distortion.clear();
  truth.cx = 639.5;
  truth.cy = 359.5;
  const std::vector<TargetView> views = Views(truth, 0.0, 8, 1);
  const ZhangInitialization init = InitializeIntrinsicsZhang(views, truth.width, truth.height, truth.type, 4);
  EXPECT_EQ(init.method, ZhangMethod::kCentredPrincipalPoint);
  EXPECT_NEAR(init.camera.fx, truth.fx, 0.05 * truth.fx);
}

TEST(ZhangInitialization, NoDataFallsBackToGuess) {
  const ZhangInitialization init = InitializeIntrinsicsZhang({}, 640, 480, CameraModelType::kPinholeRadtan, 4);
  EXPECT_EQ(init.method, ZhangMethod::kGuess);
  EXPECT_DOUBLE_EQ(init.camera.fx, 640);
  EXPECT_EQ(init.camera.distortion.size(), 4u);
}

TEST(ZhangInitialization, ExactViewsGiveTheTruth) {
  CameraModel truth = TrueRadtan();
  truth.distortion.clear();
  const std::vector<TargetView> views = Views(truth, 0.0, 9, 6);
  const ZhangInitialization init = InitializeIntrinsicsZhang(views, truth.width, truth.height, truth.type, 4);
  EXPECT_EQ(init.method, ZhangMethod::kFull);
  EXPECT_NEAR(init.camera.fx, truth.fx, 1e-6 * truth.fx);
  EXPECT_NEAR(init.camera.cy, truth.cy, 1e-4);
  for (const auto& pose : init.camera_from_target) EXPECT_TRUE(pose.has_value());
}

}  // namespace
}  // namespace org::calib
