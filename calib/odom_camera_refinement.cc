#include "calib/odom_camera_refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>

#include <ceres/ceres.h>
#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "calib/arrow_tridiagonal_inverse.h"
#include "calib/reprojection_cost.h"
#include "calib/robust_scale.h"
#include "calib/wheel_odometry.h"
#include "core/error.h"
#include "core/fixed_format.h"
#include "core/progress.h"

namespace org::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

template <typename T>
T WrapAngle(const T& a) {
  using std::atan2;
  using std::cos;
  using std::sin;
  return atan2(sin(a), cos(a));
}

// Corner reprojection through the whole chain odom_from_target -> base -> camera.
struct ChainCornerCost {
  ChainCornerCost(const CameraModel& camera, const Eigen::Vector3d& p_in_target, const Eigen::Vector2d& pixel,
                  double sigma)
      : type(camera.type), p(p_in_target), observed(pixel), inv_sigma(1.0 / sigma) {
    num_distortion = static_cast<int>(camera.distortion.size());
    intrinsics = PackIntrinsics(camera, num_distortion);
  }

  template <typename T>
  bool operator()(const T* xq, const T* xt, const T* tq, const T* tt, const T* base, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using std::cos;
    using std::sin;
    const Eigen::Map<const Eigen::Quaternion<T>> q_x(xq), q_t(tq);
    const Eigen::Map<const Vec3> t_x(xt), t_t(tt);
    const Vec3 p_odom = q_t * p.cast<T>() + t_t;
    const T c = cos(base[2]), s = sin(base[2]);
    const T dx = p_odom.x() - base[0], dy = p_odom.y() - base[1];
    const Vec3 p_base(c * dx + s * dy, -s * dx + c * dy, p_odom.z());
    const Vec3 p_cam = q_x.conjugate() * (p_base - t_x);
    T intr[9];
    for (size_t i = 0; i < intrinsics.size() && i < 9; ++i) intr[i] = T(intrinsics[i]);
    T pixel[2];
    ProjectWithIntrinsics(type, intr, num_distortion, p_cam.data(), pixel);
    residual[0] = (pixel[0] - T(observed.x())) * T(inv_sigma);
    residual[1] = (pixel[1] - T(observed.y())) * T(inv_sigma);
    return true;
  }

  CameraModelType type;
  Eigen::Vector3d p;
  Eigen::Vector2d observed;
  double inv_sigma;
  int num_distortion = 0;
  std::vector<double> intrinsics;
};

// The predicted planar motion inv(B_i) B_j.
template <typename T>
void RelativePlanar(const T* bi, const T* bj, T* out) {
  using std::cos;
  using std::sin;
  const T c = cos(bi[2]), s = sin(bi[2]);
  const T dx = bj[0] - bi[0], dy = bj[1] - bi[1];
  out[0] = c * dx + s * dy;
  out[1] = -s * dx + c * dy;
  out[2] = WrapAngle(bj[2] - bi[2]);
}

struct OdometryCost {
  OdometryCost(const Eigen::Vector3d& measured, const Eigen::Vector3d& sigma)
      : m(measured), inv_x(1.0 / sigma.x()), inv_y(1.0 / sigma.y()), inv_r(1.0 / sigma.z()) {}
  template <typename T>
  bool operator()(const T* bi, const T* bj, T* residual) const {
    T rel[3];
    RelativePlanar(bi, bj, rel);
    residual[0] = (rel[0] - T(m.x())) * T(inv_x);
    residual[1] = (rel[1] - T(m.y())) * T(inv_y);
    residual[2] = WrapAngle(rel[2] - T(m.z())) * T(inv_r);
    return true;
  }
  Eigen::Vector3d m;
  double inv_x, inv_y, inv_r;
};

// With wheel_rotation_in_wheel_units, the rotation residual is in units of
// wheel angle: (b / r) (th_base -
// th_wheels) = (b th_base - (rr dr - rl dl)) / r, r = (rl + rr) / 2, times
// the constant r_ref / b_ref of the initial wheels so that its scale is that
// of a rotation. The noise is in the wheel angles, and the camera pins
// th_base far better than the wheels measure it, so this regresses the
// wheels on the camera. The plain th_base - th_wheels would regress the
// camera on noisy wheel angles and shrink 1/b by var(noise) / var(rotation
// per step): with 0.002 rad of rotation noise per frame against ~0.01 rad
// turned per frame, b came out ~3 % too large (errors in variables). (Only
// b / r may scale the residual: scaling rl, rr and b together leaves the
// wheel odometry's rotation unchanged and must not shrink the residual.)
struct WheelOdometryCost {
  WheelOdometryCost(std::vector<Eigen::Vector2d> steps, const Eigen::Vector3d& sigma, const WheelOdometryParams& ref,
                    bool in_wheel_units)
      : steps(std::move(steps)), inv_x(1.0 / sigma.x()), inv_y(1.0 / sigma.y()), inv_r(1.0 / sigma.z()),
        ref_r_over_b(0.5 * (ref.wheel_radius_left + ref.wheel_radius_right) / ref.wheel_base),
        in_wheel_units(in_wheel_units) {}
  template <typename T>
  bool operator()(const T* bi, const T* bj, const T* wheels, T* residual) const {
    T rel[3], x, y, th;
    RelativePlanar(bi, bj, rel);
    IntegrateDiffDrive(wheels[0], wheels[1], wheels[2], steps, &x, &y, &th);
    residual[0] = (rel[0] - x) * T(inv_x);
    residual[1] = (rel[1] - y) * T(inv_y);
    residual[2] = WrapAngle(rel[2] - th) * T(inv_r);
    if (in_wheel_units) residual[2] *= wheels[2] / (T(0.5) * (wheels[0] + wheels[1])) * T(ref_r_over_b);
    return true;
  }
  std::vector<Eigen::Vector2d> steps;
  double inv_x, inv_y, inv_r, ref_r_over_b;
  bool in_wheel_units;
};

Eigen::Vector3d Planar(const Rigid3& pose) {
  return Eigen::Vector3d(pose.translation.x(), pose.translation.y(), PlanarAngle(pose.rotation));
}

// Jacobian of the mount angles w.r.t. Ceres' quaternion tangent (left
// perturbation q' = [cos|d|, sin|d| d/|d|] * q), numerically.
Eigen::Matrix3d MountAngleJacobian(const Eigen::Quaterniond& q) {
  Eigen::Matrix3d J;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = h;
    const Eigen::Quaterniond dq(std::cos(h), std::sin(h) * d.x() / h, std::sin(h) * d.y() / h, std::sin(h) * d.z() / h);
    const MountAngles plus = MountAnglesOf((dq * q).toRotationMatrix());
    const Eigen::Quaterniond dqm(std::cos(h), -std::sin(h) * d.x() / h, -std::sin(h) * d.y() / h, -std::sin(h) * d.z() / h);
    const MountAngles minus = MountAnglesOf((dqm * q).toRotationMatrix());
    J(0, k) = WrapAngle(plus.yaw - minus.yaw) / (2 * h);
    J(1, k) = WrapAngle(plus.pitch - minus.pitch) / (2 * h);
    J(2, k) = WrapAngle(plus.roll - minus.roll) / (2 * h);
  }
  return J;
}

// Residual groups of the problem: 0 corners (both rows of a corner block);
// 1, 2, 3 the along, across and rotation rows of an odometry block.
constexpr int kGroups = 4;

// The Jacobian's columns: the first `head` and the last `tail` are
// globals, the 3 * frames between them the per-frame base poses.
struct ColumnLayout {
  int head = 0, frames = 0, tail = 0;
  int Globals() const { return head + tail; }
  int Columns() const { return Globals() + 3 * frames; }
};

// Where one column lives in the arrow-tridiagonal normal matrix: a global
// (frame -1, index among the globals) or a frame's pose (index 0..2).
struct ColumnPlace {
  int frame = -1;
  int index = 0;
};

std::vector<ColumnPlace> ColumnPlaces(const ColumnLayout& layout) {
  std::vector<ColumnPlace> places(static_cast<size_t>(layout.Columns()));
  for (int col = 0; col < layout.Columns(); ++col) {
    ColumnPlace& p = places[static_cast<size_t>(col)];
    if (col < layout.head) {
      p.index = col;
    } else if (col < layout.head + 3 * layout.frames) {
      p.frame = (col - layout.head) / 3;
      p.index = (col - layout.head) % 3;
    } else {
      p.index = col - 3 * layout.frames;
    }
  }
  return places;
}

// N = J'J of the rows, by blocks, with a ridge of 1e-9 of each diagonal
// entry plus 1e-12 of the largest (directions no residual touches, e.g. a
// gauge, then stay harmless: no row has a component along them). nullopt
// if a row couples frames more than one apart (not arrow-tridiagonal).
std::optional<ArrowTridiagonal> NormalBlocks(const ceres::CRSMatrix& jac, const ColumnLayout& layout,
                                             const std::vector<ColumnPlace>& places) {
  ArrowTridiagonal n = ArrowTridiagonal::Zero(layout.Globals(), layout.frames);
  for (int row = 0; row < jac.num_rows; ++row) {
    for (int i = jac.rows[row]; i < jac.rows[row + 1]; ++i) {
      const ColumnPlace& pi = places[static_cast<size_t>(jac.cols[i])];
      for (int j = jac.rows[row]; j < jac.rows[row + 1]; ++j) {
        const ColumnPlace& pj = places[static_cast<size_t>(jac.cols[j])];
        const double v = jac.values[i] * jac.values[j];
        if (pi.frame < 0 && pj.frame < 0) {
          n.a(pi.index, pj.index) += v;
        } else if (pi.frame < 0) {
          n.c[static_cast<size_t>(pj.frame)](pi.index, pj.index) += v;
        } else if (pj.frame < 0) {
          continue;  // the transpose of C
        } else if (pi.frame == pj.frame) {
          n.d[static_cast<size_t>(pi.frame)](pi.index, pj.index) += v;
        } else if (pj.frame == pi.frame + 1) {
          n.u[static_cast<size_t>(pi.frame)](pi.index, pj.index) += v;
        } else if (pi.frame != pj.frame + 1) {
          return std::nullopt;
        }
      }
    }
  }
  double scale = n.a.rows() > 0 ? n.a.diagonal().maxCoeff() : 0.0;
  for (const Eigen::Matrix3d& d : n.d) scale = std::max(scale, d.diagonal().maxCoeff());
  const double floor = 1e-12 * std::max(scale, 1e-30);
  for (Eigen::Index i = 0; i < n.a.rows(); ++i) n.a(i, i) += 1e-9 * n.a(i, i) + floor;
  for (Eigen::Matrix3d& d : n.d) d.diagonal() += 1e-9 * d.diagonal() + Eigen::Vector3d::Constant(floor);
  return n;
}

// Entry (i, j) of N^-1 from its selected blocks (both columns of one row).
double InverseEntry(const ArrowTridiagonalInverse& s, const ColumnPlace& i, const ColumnPlace& j) {
  if (i.frame < 0 && j.frame < 0) return s.aa(i.index, j.index);
  if (i.frame < 0) return s.ak[static_cast<size_t>(j.frame)](i.index, j.index);
  if (j.frame < 0) return s.ak[static_cast<size_t>(i.frame)](j.index, i.index);
  if (i.frame == j.frame) return s.kk[static_cast<size_t>(i.frame)](i.index, j.index);
  if (j.frame == i.frame + 1) return s.next[static_cast<size_t>(i.frame)](i.index, j.index);
  return s.next[static_cast<size_t>(j.frame)](j.index, i.index);
}

// The factor each group's sigma is off by, from its whitened residuals at
// the solution: the robust scale of its studentised residuals
// r_i / sqrt(1 - h_i), with h_i = j_i^T N^-1 j_i (N = J^T J of the whole
// problem) the share of row i the parameters absorb. Without it a group
// that is weighted up fits the parameters better, shows smaller residuals,
// gets weighted up again, and collapses (as in Foerstner's variance
// component estimation, which divides by the redundancy n_g - sum h_i). A
// group with under 10 usable rows keeps its sigma (factor 1).

NoiseScale ResidualNoiseScale(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& corners,
                              const std::vector<ceres::ResidualBlockId>& odometry,
                              const std::vector<double*>& free_blocks, const ColumnLayout& layout) {
  ceres::Problem::EvaluateOptions eval;
  eval.parameter_blocks = free_blocks;
  eval.residual_blocks = corners;
  eval.residual_blocks.insert(eval.residual_blocks.end(), odometry.begin(), odometry.end());
  eval.apply_loss_function = false;
  std::vector<double> residuals;
  ceres::CRSMatrix jac;
  NoiseScale none;
  if (!problem.Evaluate(eval, nullptr, &residuals, nullptr, &jac)) return none;
  if (jac.num_cols != layout.Columns()) return none;
  const size_t corner_rows = 2 * corners.size();
  auto group_of = [&](size_t row) { return row < corner_rows ? 0 : 1 + static_cast<int>((row - corner_rows) % 3); };
  const std::vector<ColumnPlace> places = ColumnPlaces(layout);
  const std::optional<ArrowTridiagonal> normal = NormalBlocks(jac, layout, places);
  if (!normal) return none;
  const std::optional<ArrowTridiagonalInverse> inverse = InvertArrowTridiagonal(*normal);
  if (!inverse) return none;

  // Studentised residuals r_i / sqrt(1 - h_i), h_i = j_i^T N^-1 j_i the
  // row's leverage; rows the parameters nearly absorb (1 - h_i < 0.05) say
  // nothing of the noise.
  std::array<std::vector<double>, kGroups> studentised;
  for (int row = 0; row < jac.num_rows; ++row) {
    double h = 0;
    for (int a = jac.rows[row]; a < jac.rows[row + 1]; ++a) {
      for (int b = jac.rows[row]; b < jac.rows[row + 1]; ++b) {
        h += jac.values[a] * jac.values[b] *
             InverseEntry(*inverse, places[static_cast<size_t>(jac.cols[a])], places[static_cast<size_t>(jac.cols[b])]);
      }
    }
    if (1.0 - h >= 0.05) {
      studentised[group_of(static_cast<size_t>(row))].push_back(residuals[static_cast<size_t>(row)] / std::sqrt(1.0 - h));
    }
  }
  std::array<double, kGroups> factor;
  for (int g = 0; g < kGroups; ++g) {
    const size_t used = studentised[g].size();
    const double scale = RobustScale(std::move(studentised[g]));
    factor[g] = used >= 10 && scale > 1e-12 ? std::clamp(scale, 0.1, 10.0) : 1.0;
  }
  return {factor[0], factor[1], factor[2], factor[3]};
}

}  // namespace

NoiseScale NoiseScale::operator*(const NoiseScale& o) const {
  return {corners * o.corners, along * o.along, across * o.across, rotation * o.rotation};
}

double NoiseScale::MaxRelativeChange() const {
  double m = 0;
  for (double v : {corners, along, across, rotation}) m = std::max(m, std::abs(v - 1.0));
  return m;
}

bool OdomCameraRefinementOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(pixel_sigma > 0)) return fail("pixel_sigma must be > 0");
  if (!(huber_corners > 0) || !(huber_odometry > 0)) return fail("huber scales must be > 0");
  if (!(odom_sigma_translation_m > 0) || !(odom_sigma_lateral_m > 0) || !(odom_sigma_rotation_rad > 0)) {
    return fail("odometry sigma floors must be > 0");
  }
  if (!(odom_sigma_translation_rel >= 0) || !(odom_sigma_lateral_rel >= 0) || !(odom_sigma_rotation_rel >= 0)) {
    return fail("relative odometry sigmas must be >= 0");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (noise_rounds < 0) return fail("noise_rounds must be >= 0");
  if (!(noise_tolerance > 0)) return fail("noise_tolerance must be > 0");
  return true;
}

OdomCameraRefinementResult RefineOdomCamera(const CameraModel& camera, const std::vector<RigFrame>& frames,
                                            const PlanarHandEyeResult& initial,
                                            const std::optional<WheelOdometryParams>& nominal_wheels,
                                            const OdomCameraRefinementOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("odom-camera refinement: " + why);
  OdomCameraRefinementResult result;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].cam_from_target && frames[i].view.size() >= 4) result.frames_used.push_back(i);
  }
  const size_t n = result.frames_used.size();
  if (n < 3) throw Error("odom-camera refinement: fewer than 3 frames saw the target");

  bool all_wheels = true;
  for (const RigFrame& f : frames) all_wheels = all_wheels && f.wheel_angles.has_value();
  const bool use_wheels = options.estimate_wheels && all_wheels;
  WheelOdometryParams w0 = initial.wheels ? *initial.wheels : nominal_wheels.value_or(WheelOdometryParams{});

  // Parameters.
  const Rigid3& X0 = initial.base_from_camera;
  const RigFrame& first = frames[result.frames_used[0]];
  const Rigid3 T0 = first.odom_from_base * X0 * *first.cam_from_target;
  double xq[4] = {X0.rotation.x(), X0.rotation.y(), X0.rotation.z(), X0.rotation.w()};
  double xt[3] = {X0.translation.x(), X0.translation.y(), X0.translation.z()};
  double tq[4] = {T0.rotation.x(), T0.rotation.y(), T0.rotation.z(), T0.rotation.w()};
  double tt[3] = {T0.translation.x(), T0.translation.y(), T0.translation.z()};
  double wheels[3] = {w0.wheel_radius_left, w0.wheel_radius_right, w0.wheel_base};
  std::vector<std::array<double, 3>> bases(n);
  for (size_t k = 0; k < n; ++k) {
    const RigFrame& f = frames[result.frames_used[k]];
    const Eigen::Vector3d b = k == 0 ? Planar(f.odom_from_base)
                                     : Planar(T0 * f.cam_from_target->Inverse() * X0.Inverse());
    bases[k] = {b.x(), b.y(), b.z()};
  }

  // The odometry steps between consecutive used frames, and their measured motion and assumed sigma.
  std::vector<std::vector<Eigen::Vector2d>> wheel_steps(n > 0 ? n - 1 : 0);
  std::vector<Eigen::Vector3d> measured(n), step_sigma(n);
  // Each frame-to-frame step's sigma is floor + rel * its motion; a step
  // between used frames i < j (frames between did not see the target) sums
  // them in quadrature: per-frame noise is independent, so a spin in place
  // of 2 pi over 40 frames is known to about rel / sqrt(40) of its angle,
  // not rel.
  auto frame_step_sigma = [&](const Eigen::Vector3d& m) {
    const double length = m.head<2>().norm();
    return Eigen::Vector3d(options.odom_sigma_translation_m + options.odom_sigma_translation_rel * length,
                           options.odom_sigma_lateral_m + options.odom_sigma_lateral_rel * length,
                           options.odom_sigma_rotation_rad + options.odom_sigma_rotation_rel * std::abs(m.z()));
  };
  for (size_t k = 0; k + 1 < n; ++k) {
    const size_t i = result.frames_used[k], j = result.frames_used[k + 1];
    Eigen::Vector3d variance = Eigen::Vector3d::Zero();
    for (size_t s = i; s < j; ++s) {
      Eigen::Vector3d m;
      if (use_wheels) {
        wheel_steps[k].push_back(*frames[s + 1].wheel_angles - *frames[s].wheel_angles);
        m = Planar(IntegrateDiffDrive(w0, {wheel_steps[k].back()}));
      } else {
        m = Planar(frames[s].odom_from_base.Inverse() * frames[s + 1].odom_from_base);
      }
      variance += frame_step_sigma(m).cwiseAbs2();
    }
    measured[k] = use_wheels ? Planar(IntegrateDiffDrive(w0, wheel_steps[k]))
                             : Planar(frames[i].odom_from_base.Inverse() * frames[j].odom_from_base);
    step_sigma[k] = variance.cwiseSqrt();
  }

  // One problem per noise round: the assumed sigmas times `scale` (corners;
  // odometry along, across, rotation).
  struct Built {
    std::unique_ptr<ceres::Problem> problem;
    std::vector<ceres::ResidualBlockId> corner_ids, odometry_ids;
  };
  auto build = [&](const NoiseScale& scale) {
    Built b;
    b.problem = std::make_unique<ceres::Problem>();
    ceres::Problem& problem = *b.problem;
    for (size_t k = 0; k < n; ++k) {
      const RigFrame& f = frames[result.frames_used[k]];
      for (const CornerObservation& c : f.view.corners) {
        auto* cost = new ceres::AutoDiffCostFunction<ChainCornerCost, 2, 4, 3, 4, 3, 3>(
            new ChainCornerCost(camera, c.p_in_target, c.pixel, options.pixel_sigma * scale.corners));
        b.corner_ids.push_back(problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_corners), xq, xt, tq,
                                                        tt, bases[k].data()));
      }
    }
    for (size_t k = 0; k + 1 < n; ++k) {
      const Eigen::Vector3d sigma = step_sigma[k].cwiseProduct(Eigen::Vector3d(scale.along, scale.across, scale.rotation));
      ceres::LossFunction* loss = new ceres::HuberLoss(options.huber_odometry);
      if (use_wheels) {
        auto* cost = new ceres::AutoDiffCostFunction<WheelOdometryCost, 3, 3, 3, 3>(
            new WheelOdometryCost(wheel_steps[k], sigma, w0, options.wheel_rotation_in_wheel_units));
        b.odometry_ids.push_back(problem.AddResidualBlock(cost, loss, bases[k].data(), bases[k + 1].data(), wheels));
      } else {
        auto* cost = new ceres::AutoDiffCostFunction<OdometryCost, 3, 3, 3>(new OdometryCost(measured[k], sigma));
        b.odometry_ids.push_back(problem.AddResidualBlock(cost, loss, bases[k].data(), bases[k + 1].data()));
      }
    }
    problem.SetManifold(xq, new ceres::EigenQuaternionManifold());
    problem.SetManifold(tq, new ceres::EigenQuaternionManifold());
    problem.SetManifold(xt, new ceres::SubsetManifold(3, {2}));  // z: the given height
    problem.SetParameterBlockConstant(bases[0].data());           // gauge
    if (use_wheels) {
      for (int i = 0; i < 3; ++i) problem.SetParameterLowerBound(wheels, i, 1e-4);
    }
    return b;
  };

  std::vector<double*> free_blocks = {xq, xt, tq, tt};
  for (size_t k = 1; k < n; ++k) free_blocks.push_back(bases[k].data());
  if (use_wheels) free_blocks.push_back(wheels);
  // Tangent sizes: rotation 3, x and y 2 (z is fixed), target 3 + 3, then the bases, then the wheels.
  const ColumnLayout layout{11, static_cast<int>(n) - 1, use_wheels ? 3 : 0};

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 2;
  solver_options.function_tolerance = 1e-10;
  solver_options.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  NoiseScale scale;
  Built built;
  double last_change = 0;
  for (int round = 0;; ++round) {
    built = build(scale);
    ceres::Solve(solver_options, built.problem.get(), &summary);
    result.iterations += static_cast<int>(summary.iterations.size());
    if (!summary.IsSolutionUsable()) throw Error("odom-camera refinement failed: " + summary.message);
    if (round >= options.noise_rounds) {
      if (last_change > 0.25) {
        result.warnings.push_back("the residual noise scales still moved by " + FormatFixed(100 * last_change, 0) + " %" +
                                  " in the last of " + std::to_string(round) +
                                  " rounds: the parameter sigmas are less certain (raise --noise-rounds)");
      }
      break;
    }
    const NoiseScale step = ResidualNoiseScale(*built.problem, built.corner_ids, built.odometry_ids, free_blocks, layout);
    result.noise_rounds = round + 1;
    last_change = step.MaxRelativeChange();
    if (last_change < options.noise_tolerance) break;
    scale = scale * step;
  }
  result.noise_scale = scale;
  result.num_corners = static_cast<int>(built.corner_ids.size());
  result.solver_report = summary.BriefReport();
  if (summary.termination_type == ceres::NO_CONVERGENCE) {
    result.warnings.push_back("refinement stopped at max_iterations before converging");
  }
  ceres::Problem& problem = *built.problem;

  result.base_from_camera = Rigid3(Eigen::Quaterniond(xq[3], xq[0], xq[1], xq[2]), Eigen::Vector3d(xt[0], xt[1], xt[2]));
  result.angles = MountAnglesOf(result.base_from_camera.RotationMatrix());
  result.odom_from_target = Rigid3(Eigen::Quaterniond(tq[3], tq[0], tq[1], tq[2]), Eigen::Vector3d(tt[0], tt[1], tt[2]));
  if (use_wheels) {
    WheelOdometryParams w;
    w.wheel_radius_left = wheels[0];
    w.wheel_radius_right = wheels[1];
    w.wheel_base = wheels[2];
    result.wheels = w;
  }
  for (size_t k = 0; k < n; ++k) result.odom_from_base.push_back(PlanarPose(bases[k][0], bases[k][1], bases[k][2]));

  // Unwhitened residuals.
  double sum_px = 0;
  for (size_t k = 0; k < n; ++k) {
    const RigFrame& f = frames[result.frames_used[k]];
    const Rigid3 cam_from_target = result.base_from_camera.Inverse() * result.odom_from_base[k].Inverse() * result.odom_from_target;
    for (const CornerObservation& c : f.view.corners) {
      sum_px += (camera.Project(cam_from_target * c.p_in_target) - c.pixel).squaredNorm();
    }
  }
  result.reprojection_rms_px = std::sqrt(sum_px / std::max(1, result.num_corners));
  double sum_t = 0, sum_r = 0;
  for (size_t k = 0; k + 1 < n; ++k) {
    const Eigen::Vector3d m = use_wheels ? Planar(IntegrateDiffDrive(*result.wheels, wheel_steps[k])) : measured[k];
    double rel[3];
    RelativePlanar(bases[k].data(), bases[k + 1].data(), rel);
    sum_t += (Eigen::Vector2d(rel[0], rel[1]) - m.head<2>()).squaredNorm();
    sum_r += std::pow(WrapAngle(rel[2] - m.z()), 2);
  }
  const double steps = std::max<size_t>(1, n - 1);
  result.odometry_rms_translation_m = std::sqrt(sum_t / steps);
  result.odometry_rms_rotation_deg = std::sqrt(sum_r / steps) * kRadToDeg;

  if (options.compute_covariance) {
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::SPARSE_QR;
    cov_options.num_threads = 2;
    ceres::Covariance covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> blocks = {{xq, xq}, {xt, xt}};
    if (use_wheels) blocks.push_back({wheels, wheels});
    if (covariance.Compute(blocks, &problem)) {
      // Without noise rounds, the posterior variance factor chi^2 / dof of
      // the whole problem; with them, each group's sigma already is its
      // residuals' robust scale.
      const int dof = summary.num_residuals_reduced - summary.num_effective_parameters_reduced;
      const double s2 = options.noise_rounds > 0 ? 1.0 : dof > 0 ? 2.0 * summary.final_cost / dof : 1.0;
      Eigen::Matrix3d cq;
      covariance.GetCovarianceBlockInTangentSpace(xq, xq, cq.data());
      const Eigen::Matrix3d J = MountAngleJacobian(result.base_from_camera.rotation);
      const Eigen::Matrix3d ca = J * cq * J.transpose() * s2;
      result.sigma_angles_deg = ca.diagonal().cwiseMax(0.0).cwiseSqrt() * kRadToDeg;
      double ct[9];
      covariance.GetCovarianceBlock(xt, xt, ct);
      result.sigma_xy_m = Eigen::Vector2d(std::sqrt(std::max(0.0, ct[0] * s2)), std::sqrt(std::max(0.0, ct[4] * s2)));
      if (use_wheels) {
        double cw[9];
        covariance.GetCovarianceBlock(wheels, wheels, cw);
        result.sigma_wheels_m = Eigen::Vector3d(std::sqrt(std::max(0.0, cw[0] * s2)), std::sqrt(std::max(0.0, cw[4] * s2)),
                                                std::sqrt(std::max(0.0, cw[8] * s2)));
      }
      result.covariance_ok = true;
    } else {
      result.warnings.push_back("the covariance is rank deficient: the motion does not determine every parameter");
    }
  }
  return result;
}

}  // namespace org::calib
