#include "calib/intrinsics_solver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "calib/reprojection_cost.h"
#include "core/error.h"
#include "core/logging.h"

namespace org::calib {

std::string RobustLossToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "unknown";
}

RobustLoss RobustLossFromString(const std::string& name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw UsageError("unknown robust loss '" + name + "' (expected none, huber or cauchy)");
}

bool IntrinsicsSolverOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(loss_scale_px > 0)) return fail("loss_scale_px must be > 0");
  if (!(outlier_k_sigma > 1)) return fail("outlier_k_sigma must be > 1");
  if (max_rejection_rounds < 0) return fail("max_rejection_rounds must be >= 0");
  if (!(outlier_warn_fraction >= 0 && outlier_warn_fraction <= 1)) return fail("outlier_warn_fraction must be in [0, 1]");
  if (min_corners_per_view < 4) return fail("min_corners_per_view must be >= 4");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (radtan_k3 && model != CameraModelType::kPinholeRadtan) return fail("radtan_k3 applies to pinhole-radtan only");
  return true;
}

int IntrinsicsSolverOptions::NumDistortion() const {
  if (model == CameraModelType::kPinholeEquidistant) return 4;
  return radtan_k3 ? 5 : 4;
}

namespace {

std::vector<std::string> ParameterNames(const IntrinsicsSolverOptions& o) {
  std::vector<std::string> names = {"fx", "fy", "cx", "cy"};
  if (o.model == CameraModelType::kPinholeEquidistant) {
    for (const char* n : {"k1", "k2", "k3", "k4"}) names.push_back(n);
  } else {
    for (const char* n : {"k1", "k2", "p1", "p2"}) names.push_back(n);
    if (o.radtan_k3) names.push_back("k3");
  }
  return names;
}

std::array<double, 6> PoseBlock(const Rigid3& camera_from_target) {
  const Eigen::AngleAxisd aa(camera_from_target.rotation);
  const Eigen::Vector3d v = aa.angle() * aa.axis();
  const Eigen::Vector3d& t = camera_from_target.translation;
  return {v.x(), v.y(), v.z(), t.x(), t.y(), t.z()};
}

Rigid3 PoseFromBlock(const std::array<double, 6>& b) {
  double r[9];
  ceres::AngleAxisToRotationMatrix(b.data(), ceres::ColumnMajorAdapter3x3(r));
  Eigen::Matrix3d m;
  m << r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8];
  return Rigid3(m, Eigen::Vector3d(b[3], b[4], b[5]));
}

ceres::LossFunction* MakeLoss(const IntrinsicsSolverOptions& o) {
  // Ceres losses act on the squared norm s; scale a means: quadratic below a px.
  switch (o.loss) {
    case RobustLoss::kNone: return nullptr;
    case RobustLoss::kHuber: return new ceres::HuberLoss(o.loss_scale_px);
    case RobustLoss::kCauchy: return new ceres::CauchyLoss(o.loss_scale_px);
  }
  return nullptr;
}

// State of the bundle adjustment across rejection rounds.
struct Problem {
  const std::vector<TargetView>* views = nullptr;
  const IntrinsicsSolverOptions* options = nullptr;
  int num_distortion = 0;
  std::vector<double> intrinsics;
  std::vector<std::array<double, 6>> poses;
  std::vector<bool> view_used;
  std::vector<std::vector<bool>> inlier;  // [view][corner]

  Eigen::Vector2d Error(size_t v, size_t c) const {
    const CornerObservation& obs = (*views)[v].corners[c];
    double p_in_cam[3];
    const double p[3] = {obs.p_in_target.x(), obs.p_in_target.y(), obs.p_in_target.z()};
    ceres::AngleAxisRotatePoint(poses[v].data(), p, p_in_cam);
    for (int i = 0; i < 3; ++i) p_in_cam[i] += poses[v][3 + i];
    double pixel[2];
    ProjectWithIntrinsics(options->model, intrinsics.data(), num_distortion, p_in_cam, pixel);
    return Eigen::Vector2d(pixel[0], pixel[1]) - obs.pixel;
  }

  int NumInliers(size_t v) const {
    return static_cast<int>(std::count(inlier[v].begin(), inlier[v].end(), true));
  }

  // Builds the Ceres problem over inlier corners of used views.
  void Build(ceres::Problem* problem, bool robust) {
    for (size_t v = 0; v < views->size(); ++v) {
      if (!view_used[v]) continue;
      for (size_t c = 0; c < (*views)[v].corners.size(); ++c) {
        if (!inlier[v][c]) continue;
        const CornerObservation& obs = (*views)[v].corners[c];
        problem->AddResidualBlock(MakeCornerCost(options->model, num_distortion, obs.p_in_target, obs.pixel),
                                  robust ? MakeLoss(*options) : nullptr, intrinsics.data(), poses[v].data());
      }
    }
  }

  int Solve() {
    ceres::Problem problem;
    Build(&problem, true);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = options->max_iterations;
    so.function_tolerance = 1e-14;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-14;
    so.num_threads = options->num_threads;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    Log().debug("intrinsics: {}", summary.BriefReport());
    return static_cast<int>(summary.iterations.size());
  }

  // Drops views whose inlier count fell below the minimum; returns how many.
  int DropThinViews(std::vector<ViewSolution>* out) {
    int dropped = 0;
    for (size_t v = 0; v < views->size(); ++v) {
      if (view_used[v] && NumInliers(v) < options->min_corners_per_view) {
        view_used[v] = false;
        (*out)[v].drop_reason = "fewer than " + std::to_string(options->min_corners_per_view) +
                                " corners left after outlier rejection";
        ++dropped;
      }
    }
    return dropped;
  }

  // One k-sigma round; returns the number of newly rejected corners.
  int RejectOutliers(double* sigma_out) {
    std::vector<double> norms;
    for (size_t v = 0; v < views->size(); ++v) {
      if (!view_used[v]) continue;
      for (size_t c = 0; c < inlier[v].size(); ++c) {
        if (inlier[v][c]) norms.push_back(Error(v, c).norm());
      }
    }
    if (norms.size() < 10) return 0;
    std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
    const double sigma = norms[norms.size() / 2] / std::sqrt(2.0 * std::log(2.0));
    *sigma_out = sigma;
    // Never reject below a noise floor: an exact synthetic fit has sigma ~ 0.
    const double threshold = std::max(options->outlier_k_sigma * sigma, 1e-3);
    int rejected = 0;
    for (size_t v = 0; v < views->size(); ++v) {
      if (!view_used[v]) continue;
      for (size_t c = 0; c < inlier[v].size(); ++c) {
        if (inlier[v][c] && Error(v, c).norm() > threshold) {
          inlier[v][c] = false;
          ++rejected;
        }
      }
    }
    return rejected;
  }
};

void ComputeCovariance(Problem* p, IntrinsicsSolution* out) {
  ceres::Problem problem;
  p->Build(&problem, false);
  const int n_params = IntrinsicsBlockSize(p->num_distortion) + 6 * out->num_views_used;
  const int n_res = 2 * (out->num_corners - out->num_rejected);
  if (n_res <= n_params) {
    out->warnings.push_back("too few corners for parameter uncertainties");
    return;
  }
  double ssr = 0;
  for (const CornerResidual& r : out->residuals) {
    if (r.inlier) ssr += r.error.squaredNorm();
  }
  const double variance = ssr / (n_res - n_params);
  out->residual_sigma_px = std::sqrt(variance);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;  // SuiteSparse: scales to hundreds of views
  co.num_threads = p->options->num_threads;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{p->intrinsics.data(), p->intrinsics.data()}};
  if (!covariance.Compute(blocks, &problem)) {
    out->warnings.push_back("the parameter covariance is rank deficient (views too similar?): no uncertainties");
    return;
  }
  const int n = IntrinsicsBlockSize(p->num_distortion);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(n, n);
  covariance.GetCovarianceBlock(p->intrinsics.data(), p->intrinsics.data(), c.data());
  out->covariance = c * variance;
  out->sigmas.resize(n);
  for (int i = 0; i < n; ++i) out->sigmas[i] = std::sqrt(std::max(0.0, out->covariance(i, i)));
  out->covariance_ok = out->covariance.allFinite();
}

void Summarize(const Problem& p, IntrinsicsSolution* out, int width, int height) {
  const std::vector<TargetView>& views = *p.views;
  out->camera = UnpackIntrinsics(p.intrinsics.data(), p.num_distortion, p.options->model, width, height);
  out->parameters = p.intrinsics;
  out->residuals.clear();
  out->num_corners = out->num_rejected = out->num_views_used = 0;
  double sum = 0;
  int n_in = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    ViewSolution& vs = out->views[v];
    vs.used = p.view_used[v];
    vs.num_rejected = 0;
    vs.rms_px = vs.max_error_px = 0;
    if (!vs.used) continue;
    vs.drop_reason.clear();
    vs.camera_from_target = PoseFromBlock(p.poses[v]);
    ++out->num_views_used;
    double view_sum = 0;
    int view_n = 0;
    for (size_t c = 0; c < views[v].corners.size(); ++c) {
      CornerResidual r;
      r.view = static_cast<int>(v);
      r.corner = static_cast<int>(c);
      r.pixel = views[v].corners[c].pixel;
      r.error = p.Error(v, c);
      r.inlier = p.inlier[v][c];
      out->residuals.push_back(r);
      ++out->num_corners;
      if (!r.inlier) {
        ++vs.num_rejected;
        ++out->num_rejected;
        continue;
      }
      view_sum += r.error.squaredNorm();
      ++view_n;
      vs.max_error_px = std::max(vs.max_error_px, r.error.norm());
    }
    vs.rms_px = view_n ? std::sqrt(view_sum / view_n) : 0.0;
    sum += view_sum;
    n_in += view_n;
  }
  out->rms_px = n_in ? std::sqrt(sum / n_in) : 0.0;
}

}  // namespace

IntrinsicsSolution SolveIntrinsics(const std::vector<TargetView>& views, int width, int height,
                                   const IntrinsicsSolverOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("intrinsics solver options: " + why);
  ORG_CHECK(width > 0 && height > 0) << "image size " << width << "x" << height;
  IntrinsicsSolution out;
  out.parameter_names = ParameterNames(options);
  const int nd = options.NumDistortion();

  // Views with enough corners take part in the initialisation.
  out.views.resize(views.size());
  std::vector<TargetView> usable;
  std::vector<size_t> usable_index;
  for (size_t v = 0; v < views.size(); ++v) {
    out.views[v].name = views[v].name;
    out.views[v].num_corners = static_cast<int>(views[v].corners.size());
    if (static_cast<int>(views[v].corners.size()) < options.min_corners_per_view) {
      out.views[v].drop_reason = "only " + std::to_string(views[v].corners.size()) + " corners";
      continue;
    }
    usable.push_back(views[v]);
    usable_index.push_back(v);
  }
  if (usable.empty()) {
    throw Error("intrinsics: no view has at least " + std::to_string(options.min_corners_per_view) +
                " target corners (" + std::to_string(views.size()) + " views given)");
  }
  const ZhangInitialization init = InitializeIntrinsicsZhang(usable, width, height, options.model, nd);
  out.initial_camera = init.camera;
  out.init_method = init.method;
  out.warnings = init.warnings;

  Problem p;
  p.views = &views;
  p.options = &options;
  p.num_distortion = nd;
  p.intrinsics = PackIntrinsics(init.camera, nd);
  p.poses.assign(views.size(), std::array<double, 6>{0, 0, 0, 0, 0, 1});
  p.view_used.assign(views.size(), false);
  p.inlier.resize(views.size());
  for (size_t v = 0; v < views.size(); ++v) p.inlier[v].assign(views[v].corners.size(), true);
  for (size_t u = 0; u < usable.size(); ++u) {
    const size_t v = usable_index[u];
    if (!init.camera_from_target[u]) {
      out.views[v].drop_reason = "no initial pose (degenerate corner layout)";
      continue;
    }
    p.poses[v] = PoseBlock(*init.camera_from_target[u]);
    p.view_used[v] = true;
  }
  if (std::none_of(p.view_used.begin(), p.view_used.end(), [](bool b) { return b; })) {
    throw Error("intrinsics: no view could be given an initial pose");
  }

  out.iterations = p.Solve();
  if (options.reject_outliers) {
    for (int round = 0; round < options.max_rejection_rounds; ++round) {
      double sigma = 0;
      const int rejected = p.RejectOutliers(&sigma);
      if (rejected == 0) break;
      Log().debug("intrinsics: rejection round {}: {} corners beyond {:.2f} sigma (sigma {:.3f} px)", round + 1,
                  rejected, options.outlier_k_sigma, sigma);
      p.DropThinViews(&out.views);
      out.rejection_rounds = round + 1;
      out.iterations += p.Solve();
    }
  }
  Summarize(p, &out, width, height);
  if (out.num_corners > 0 &&
      out.num_rejected > options.outlier_warn_fraction * static_cast<double>(out.num_corners)) {
    out.warnings.push_back("outlier rejection removed " + std::to_string(out.num_rejected) + " of " +
                           std::to_string(out.num_corners) + " corners (more than " +
                           std::to_string(static_cast<int>(std::lround(100 * options.outlier_warn_fraction))) +
                           "%): check focus, motion blur and the target's flatness");
  }
  if (options.compute_covariance) ComputeCovariance(&p, &out);
  if (!out.camera.Validate().empty()) {
    throw Error("intrinsics: the solution is invalid (" + out.camera.Validate() + ")");
  }
  return out;
}

}  // namespace org::calib
